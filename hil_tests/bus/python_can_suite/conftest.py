"""python-can's own files are imported by the bench's test of them, not collected alone: as
released they would also test python-can's virtual and UDP multicast interfaces."""

collect_ignore = ["back2back_test.py", "config.py"]
