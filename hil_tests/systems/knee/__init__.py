"""KNEE's tests. Every KNEE run fails one known row today: the profile's knee estimate in
stance (docs/knee.md: the paper's Table 2 puts M at mid-stance, where the wearer's knee is
nearly straight). A test about something else says that this is all that failed."""

ESTIMATE = "knee estimate error in "
STANCE_RMS = "knee estimate error in stance (rms)"


def failed_rows(measurements) -> list[str]:
    """The names of the failed rows of a verdict's measurements or a report's."""
    return [m["name"] if isinstance(m, dict) else m.name for m in measurements
            if (m["passed"] if isinstance(m, dict) else m.passed) is False]


def only_the_estimate_failed(measurements) -> bool:
    failed = failed_rows(measurements)
    return STANCE_RMS in failed and all(name.startswith(ESTIMATE) for name in failed)

