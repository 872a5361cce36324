"""Case is an abstract base: a subclass that names itself registers its one instance in CASES, which lists the
cases in the order of their names (the CLI's, the report's and the tests' order); one without every abstract
method cannot be made."""

import pytest

from sphbench.cases import CASES, Case, get_case
from sphbench.cases.base import MetricSpec, Parameter

EIGHT = ["beach", "bubble", "dambreak", "dambreak2", "hydrostatic", "hydrostatic2", "jet", "soliton"]


class _Complete(Case):
    """Every abstract method, trivially: the base of the toy cases below (no name: not registered)."""

    def build(self, params):
        return None

    def score(self, result):
        return []

    def inputs(self, params):
        return ()

    def null_predictions(self, params):
        return []


@pytest.fixture
def unregister():
    """Names to remove from the registry after the test, so a toy case does not outlive it."""
    names = []
    yield names
    for name in names:
        CASES.pop(name, None)


def test_the_registry_is_the_eight_cases_in_the_order_of_their_names():
    assert list(CASES) == EIGHT
    for name, case in CASES.items():
        assert isinstance(case, Case) and case.name == name
        assert get_case(name) is case and type(case).registered() is case


def test_a_case_missing_an_abstract_method_cannot_be_made():
    class NoNulls(Case):
        def build(self, params):
            return None

        def score(self, result):
            return []

        def inputs(self, params):
            return ()

    with pytest.raises(TypeError, match="null_predictions"):
        NoNulls()
    with pytest.raises(TypeError, match="abstract"):
        Case()


def test_a_named_case_missing_an_abstract_method_is_refused_and_not_registered():
    with pytest.raises(TypeError, match="inputs"):
        class NoInputs(Case, name="no_inputs"):
            def build(self, params):
                return None

            def score(self, result):
                return []

            def null_predictions(self, params):
                return []
    assert "no_inputs" not in CASES and list(CASES) == EIGHT


def test_a_new_case_registers_itself_by_its_name(unregister):
    unregister.append("toy_registered")

    class ToyCase(_Complete, name="toy_registered"):
        summary = "a toy"
        parameters = (Parameter("dx", 0.1, "m", "spacing", low=0.0),)
        metrics = (MetricSpec("e", "", "an error", source="reported: a toy"),)

    case = get_case("toy_registered")
    assert type(case) is ToyCase and ToyCase.registered() is case and case.name == "toy_registered"
    assert list(CASES) == EIGHT + ["toy_registered"]   # a later registration comes last
    assert case.resolve({"dx": "0.05"})["dx"] == 0.05 and case.describe()["summary"] == "a toy"
    with pytest.raises(TypeError, match="declared twice"):
        class Again(_Complete, name="toy_registered"):
            pass
    assert get_case("toy_registered") is case


def test_the_fixture_removed_the_toy_case():
    """Runs after the test above in this file's order: the registry is back to the eight."""
    assert list(CASES) == EIGHT


def test_an_unnamed_case_takes_its_declarations_as_keywords_and_registers_nothing():
    toy = _Complete(name="toy", summary="s", parameters=(Parameter("dx", 0.1, "m", "spacing", low=0.0),))
    assert (toy.name, toy.summary, toy.resolve()["dx"]) == ("toy", "s", 0.1)
    assert "toy" not in CASES
    with pytest.raises(TypeError, match="unknown declarations colour"):
        _Complete(colour="red")
    with pytest.raises(TypeError, match="registered no case"):
        _Complete.registered()
