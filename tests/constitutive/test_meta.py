"""Every concrete law of biogrowth.constitutive has a contract test (STYLE.md §10)."""
from __future__ import annotations

import importlib
import inspect
import pkgutil

import biogrowth.constitutive as constitutive
from biogrowth.constitutive import (DissipationPotential, EigenstrainField, ElasticEnergy,
                                    GrowthEnergy)

from . import contract, test_laws  # noqa: F401  (importing defines the test subclasses)

CONTRACTS = {
    ElasticEnergy: contract.ElasticEnergyContract,
    GrowthEnergy: contract.GrowthEnergyContract,
    DissipationPotential: contract.DissipationContract,
    EigenstrainField: contract.EigenstrainContract,
}


def all_subclasses(cls):
    seen, stack = [], list(cls.__subclasses__())
    while stack:
        c = stack.pop()
        if c not in seen:
            seen.append(c)
            stack.extend(c.__subclasses__())
    return seen


def concrete_laws():
    """Concrete subclasses of the four bases defined anywhere in biogrowth.constitutive."""
    for info in pkgutil.walk_packages(constitutive.__path__, constitutive.__name__ + "."):
        importlib.import_module(info.name)
    laws = {}
    for base in CONTRACTS:
        laws[base] = [c for c in all_subclasses(base)
                      if not inspect.isabstract(c)
                      and c.__module__.startswith(constitutive.__name__ + ".")]
    return laws


def uncovered(laws, test_classes):
    """(base, law) pairs without a test class whose ``law_class`` is the law and that runs
    the matching contract."""
    missing = []
    for base, classes in laws.items():
        for law in classes:
            if not any(t.law_class is law and issubclass(t, CONTRACTS[base])
                       for t in test_classes):
                missing.append((base.__name__, law.__name__))
    return missing


def contract_test_classes():
    return [t for t in all_subclasses(contract.LawContract)
            if t.__name__.startswith("Test") and t.law_class is not None]


def test_every_concrete_law_has_a_contract_test():
    missing = uncovered(concrete_laws(), contract_test_classes())
    assert not missing, ("concrete laws without a contract-test subclass (set law_class on a "
                         f"Test... subclass of the matching contract in test_laws.py): {missing}")


def test_the_walk_finds_the_known_laws():
    """Guard against a vacuous meta-test: the walk must see the shipped laws."""
    names = {b.__name__: {c.__name__ for c in cs} for b, cs in concrete_laws().items()}
    assert {"NeoHookean", "HGO", "Monoclinic", "ElasticSum"} <= names["ElasticEnergy"]
    assert "QuadraticGrowthEnergy" in names["GrowthEnergy"]
    assert "QuadraticDissipation" in names["DissipationPotential"]
    assert {"ConstantEigenstrain", "LinearEigenstrain"} <= names["EigenstrainField"]
    assert not any(inspect.isabstract(c) for cs in concrete_laws().values() for c in cs)


def test_an_untested_law_is_reported():
    """The check itself can fail: a new law with no test class is reported, and a test class
    of the wrong contract does not count."""
    class Orphan(constitutive.NeoHookean):
        pass

    class WrongContract(contract.DissipationContract):
        law_class = Orphan

    laws = {ElasticEnergy: [Orphan]}
    assert uncovered(laws, contract_test_classes()) == [("ElasticEnergy", "Orphan")]
    assert uncovered(laws, [WrongContract]) == [("ElasticEnergy", "Orphan")]
