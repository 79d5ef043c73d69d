"""Plant models: the physics around the boards, publishing I/O signals on the kernel's clock."""
