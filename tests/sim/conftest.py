"""The simulator's tests: `slow` marks the one full assembly (it runs in `make test` too)."""


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a whole simulated assembly (minutes of wall time)")
