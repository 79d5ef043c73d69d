"""The network contract both sides share: the DBC files (found where the package or the
checkout keeps them, loaded strictly) and the end-to-end protection of cyclic frames. The
firmware and the host import it from below; it imports nothing of either."""
