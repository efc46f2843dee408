"""The test session builds the compiled kernel first (biogrowth.compiled: once per installation, then
cached), so that every test -- and every command a test starts -- evaluates the built-in laws on the same
path, the compiled one (tests/test_compiled.py holds it equal to the numpy path)."""
from biogrowth import compiled


def pytest_sessionstart(session):
    if compiled.enabled():
        compiled.build()
