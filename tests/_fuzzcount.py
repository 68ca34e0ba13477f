"""Cases run per property test (filled by tests/test_fuzz.py, printed in the pytest summary)."""

FUZZ_CASES: dict[str, int] = {}
