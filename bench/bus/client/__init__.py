"""The clients' side of the simulated bus: the socket link to a kernel, a timed
participant (boards, plant, host), and the python-can interface ``simcan`` with its
observers."""
