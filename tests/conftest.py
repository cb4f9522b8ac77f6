import pytest

from auvsim.vehicles.vehicle import load_vehicle


@pytest.fixture(scope="session")
def remus():
    return load_vehicle("remus100")


@pytest.fixture(scope="session")
def sailfish():
    return load_vehicle("sailfish")
