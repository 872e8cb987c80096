"""Parameter declaration and validation (``bcaco.planners.base.Params`` / ``param``)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest

from bcaco.errors import InputError
from bcaco.planners.base import PLANNERS
from bcaco.planners.params import Params, ParamSpec, param, parse_param_items


@dataclass(frozen=True)
class P(Params):
    """A throwaway parameter set covering every kind of declaration (not registered)."""

    iterations: int = param(50, help="number of iterations", low=1, high=1000)
    rho: float = param(0.3, help="evaporation rate", low=0.0, high=1.0, low_open=True)
    q0: float = param(0.5, help="exploitation probability", low=0.0, high=1.0, high_open=True)
    scale: float = param(2.0, help="unbounded number")
    flag: bool = param(True, help="a switch")
    mode: str = param("estimate", help="which variant", choices=("estimate", "index"))
    patience: int | None = param(None, help="early stop after this many idle iterations", low=1)


P._planner = "test"


def message(exc_info) -> str:
    return str(exc_info.value)


class TestDefaults:
    def test_defaults(self):
        p = P()
        assert p.to_dict() == dict(
            iterations=50, rho=0.3, q0=0.5, scale=2.0, flag=True, mode="estimate", patience=None
        )
        assert type(p.iterations) is int and type(p.rho) is float and type(p.flag) is bool

    def test_frozen(self):
        p = P()
        with pytest.raises(dataclasses.FrozenInstanceError):
            p.iterations = 3  # type: ignore[misc]

    def test_replace_validates(self):
        assert dataclasses.replace(P(), iterations=7).iterations == 7
        with pytest.raises(InputError, match="iterations"):
            dataclasses.replace(P(), iterations=0)

    def test_not_registered(self):
        assert "test" not in PLANNERS
        assert all(cls.Params is not P for cls in PLANNERS.values())

    def test_equality(self):
        assert P(iterations=5) == P(iterations=5) != P()


class TestRanges:
    @pytest.mark.parametrize("value", [0, -3, 1001])
    def test_int_out_of_range(self, value):
        with pytest.raises(InputError) as ei:
            P(iterations=value)
        msg = message(ei)
        assert "test" in msg and "iterations" in msg and str(value) in msg and "[1, 1000]" in msg

    @pytest.mark.parametrize("value", [1, 1000, 500])
    def test_int_bounds_inclusive(self, value):
        assert P(iterations=value).iterations == value

    def test_open_low_bound(self):
        with pytest.raises(InputError) as ei:
            P(rho=0.0)
        msg = message(ei)
        assert "rho" in msg and "0.0" in msg and "(0, 1]" in msg
        assert P(rho=1.0).rho == 1.0
        assert P(rho=1e-9).rho == 1e-9
        with pytest.raises(InputError, match=r"\(0, 1\]"):
            P(rho=1.5)

    def test_open_high_bound(self):
        with pytest.raises(InputError) as ei:
            P(q0=1.0)
        assert "q0" in message(ei) and "[0, 1)" in message(ei)
        assert P(q0=0.0).q0 == 0.0
        with pytest.raises(InputError, match=r"\[0, 1\)"):
            P(q0=-0.1)

    def test_unbounded(self):
        assert P(scale=-1e300).scale == -1e300
        assert P(scale=3).scale == 3.0 and type(P(scale=3).scale) is float

    @pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
    def test_non_finite_float(self, value):
        with pytest.raises(InputError, match="scale"):
            P(scale=value)

    def test_optional_with_lower_bound(self):
        assert P(patience=None).patience is None
        assert P(patience=3).patience == 3
        with pytest.raises(InputError) as ei:
            P(patience=0)
        assert "patience" in message(ei) and "[1, inf) or none" in message(ei)

    def test_none_for_required(self):
        with pytest.raises(InputError, match="iterations must be set"):
            P(iterations=None)  # type: ignore[arg-type]

    def test_choices(self):
        assert P(mode="index").mode == "index"
        with pytest.raises(InputError) as ei:
            P(mode="other")
        msg = message(ei)
        assert "mode" in msg and "'other'" in msg and "estimate | index" in msg

    def test_types(self):
        with pytest.raises(InputError, match="must be an integer"):
            P(iterations=2.5)
        with pytest.raises(InputError, match="must be an integer"):
            P(iterations=True)
        assert P(iterations=3.0).iterations == 3 and type(P(iterations=3.0).iterations) is int
        assert P(iterations=np.int64(4)).iterations == 4 and type(P(iterations=np.int64(4)).iterations) is int
        with pytest.raises(InputError, match="must be a number"):
            P(rho=[0.5])  # type: ignore[arg-type]
        with pytest.raises(InputError, match="must be a number"):
            P(rho=True)
        assert type(P(rho=np.float32(0.25)).rho) is float
        with pytest.raises(InputError, match="true or false"):
            P(flag=1)  # type: ignore[arg-type]
        assert P(flag=np.bool_(False)).flag is False
        with pytest.raises(InputError, match="must be a string"):
            P(mode=3)  # type: ignore[arg-type]

    def test_int_accepts_any_integral_numpy_float(self):
        assert P(iterations=np.float32(3.0)).iterations == 3

    def test_huge_int_for_float_is_input_error(self):
        with pytest.raises(InputError, match="scale"):
            P(scale=10**400)


class TestFromMapping:
    def test_strings_are_parsed(self):
        p = P.from_mapping(
            {"iterations": "50", "rho": "0.3", "flag": "false", "mode": " index ", "patience": "7"}
        )
        assert p == P(iterations=50, rho=0.3, flag=False, mode="index", patience=7)
        assert type(p.iterations) is int and type(p.rho) is float

    @pytest.mark.parametrize("text,value", [("true", True), ("Yes", True), ("1", True), ("off", False)])
    def test_bool_strings(self, text, value):
        assert P.from_mapping({"flag": text}).flag is value

    def test_bad_bool_string(self):
        with pytest.raises(InputError, match="flag must be true or false"):
            P.from_mapping({"flag": "maybe"})

    def test_int_strings(self):
        assert P.from_mapping({"iterations": " 12 "}).iterations == 12
        assert P.from_mapping({"iterations": "1e2"}).iterations == 100
        for bad in ("abc", "2.5", "nan", "inf", ""):
            with pytest.raises(InputError) as ei:
                P.from_mapping({"iterations": bad})
            assert "must be an integer" in message(ei) and "iterations" in message(ei)
            assert "[1, 1000]" in message(ei)

    def test_int_string_out_of_range(self):
        with pytest.raises(InputError, match=r"iterations=0 is out of range \(valid: \[1, 1000\]\)"):
            P.from_mapping({"iterations": "0"})

    def test_float_strings(self):
        assert P.from_mapping({"rho": "1"}).rho == 1.0
        with pytest.raises(InputError, match="rho must be a number"):
            P.from_mapping({"rho": "abc"})
        with pytest.raises(InputError, match="rho must be finite"):
            P.from_mapping({"rho": "nan"})

    def test_none_string(self):
        assert P.from_mapping({"patience": "none"}).patience is None
        assert P.from_mapping({"patience": "None"}).patience is None
        with pytest.raises(InputError, match="must be an integer"):
            P.from_mapping({"iterations": "none"})

    def test_native_values_pass_through(self):
        assert P.from_mapping({"iterations": 9, "flag": False}) == P(iterations=9, flag=False)
        assert P.from_mapping(None) == P() == P.from_mapping({})

    def test_unknown_parameter_lists_valid_ones(self):
        with pytest.raises(InputError) as ei:
            P.from_mapping({"iterations": 5, "bogus": 1})
        msg = message(ei)
        assert "test" in msg and "'bogus'" in msg
        for name in ("iterations", "rho", "q0", "scale", "flag", "mode", "patience"):
            assert name in msg


class TestSpecs:
    def test_specs(self):
        specs = P.specs()
        assert all(isinstance(s, ParamSpec) for s in specs)
        by_name = {s.name: s for s in specs}
        assert list(by_name) == ["iterations", "rho", "q0", "scale", "flag", "mode", "patience"]
        assert by_name["iterations"] == ParamSpec(
            "iterations", "int", 50, "number of iterations", "[1, 1000]"
        )
        assert by_name["rho"].type == "float" and by_name["rho"].range == "(0, 1]"
        assert by_name["q0"].range == "[0, 1)"
        assert by_name["scale"].range == "(-inf, inf)"
        assert by_name["flag"].type == "bool" and by_name["flag"].range == "true | false"
        assert by_name["flag"].default is True
        assert by_name["mode"].type == "str" and by_name["mode"].range == "estimate | index"
        assert by_name["patience"].type == "int | None"
        assert by_name["patience"].default is None
        assert by_name["patience"].range == "[1, inf) or none"
        assert by_name["rho"].help == "evaporation rate"

    def test_spec_as_dict(self):
        d = P.specs()[0].as_dict()
        assert d == {
            "name": "iterations",
            "type": "int",
            "default": 50,
            "help": "number of iterations",
            "range": "[1, 1000]",
        }

    def test_every_default_is_valid(self):
        # Instantiating from the listed defaults gives the defaults back.
        assert P.from_mapping({s.name: s.default for s in P.specs()}) == P()


class TestParseParamItems:
    """``KEY=VALUE`` text → the keyword dict ``Params.from_mapping`` takes; one parser for the CLI's
    ``--param`` and the ROS node's ``params``, each naming its own syntax in the errors."""

    def parse(self, items):
        return parse_param_items(items, where="--opt", example="--opt iterations=100")

    def test_pairs_become_the_keyword_dict(self):
        items = ["iterations=7", " rho = 0.5 ", "patience=none", "mode=", "scale=x=y"]
        got = self.parse(items)
        assert got == {"iterations": "7", "rho": "0.5", "patience": "none", "mode": "", "scale": "x=y"}
        assert list(got) == ["iterations", "rho", "patience", "mode", "scale"]
        assert self.parse([]) == {}
        assert P.from_mapping(self.parse(["iterations=7", "patience=none", "flag=off"])) == P(
            iterations=7, patience=None, flag=False
        )

    @pytest.mark.parametrize(
        ("items", "text"),
        [
            (["iterations"], "--opt 'iterations' is not KEY=VALUE (e.g. --opt iterations=100)"),
            ([" =3"], "--opt ' =3' is not KEY=VALUE (e.g. --opt iterations=100)"),
            (["a=1", " a = 2"], "--opt a given twice (a=1 and a=2)"),
        ],
    )
    def test_errors_are_one_line_in_the_front_ends_syntax(self, items, text):
        with pytest.raises(InputError) as exc:
            self.parse(items)
        assert message(exc) == text

    def test_the_cli_and_the_ros_node_use_it(self):
        from bcaco.cli.common import parse_params as cli
        from bcaco.ros.planning import parse_params as ros

        items = ["iterations=7", " alpha = 2 ", "patience=none", "boost="]
        assert cli(items) == dict(ros(items)) == self.parse(items)
        for front, where in ((cli, "--param"), (ros, "parameter params:")):
            with pytest.raises(InputError) as exc:
                front(["ants=2", "ants=3"])
            assert message(exc) == f"{where} ants given twice (ants=2 and ants=3)"
        with pytest.raises(InputError) as exc:
            cli(["iterations"])
        assert message(exc) == "--param 'iterations' is not KEY=VALUE (e.g. --param iterations=100)"
        with pytest.raises(InputError) as exc:
            ros(["iterations"])
        assert message(exc) == (
            "parameter params: 'iterations' is not KEY=VALUE (e.g. params:=\"['iterations=100']\")"
        )
