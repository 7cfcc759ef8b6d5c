"""``prosim --help`` and ``prosim run --help`` list every registered method and solver with
each knob's default, the hierarchical knobs, the default patch size and the files a run
writes, all read from where they are defined."""
import dataclasses
import inspect

import pytest

from prosim.cli import main
from prosim.formfactors import METHODS
from prosim.hierarchical import solve as solve_hierarchical
from prosim.run import OUTPUTS
from prosim.solvers import SOLVERS


def help_text(capsys, *argv):
    with pytest.raises(SystemExit) as stop:
        main([*argv, "--help"])
    assert stop.value.code == 0
    return capsys.readouterr().out


def test_run_help_lists_every_method_solver_knob_default_and_output(capsys):
    text = help_text(capsys, "run")
    words = text.split()
    for registry in (METHODS, SOLVERS):
        for name, cls in registry.items():
            assert name in words
            unit = cls()
            for field in dataclasses.fields(cls):
                assert f"{field.name}={getattr(unit, field.name)!r}" in text, (name, field.name)
    for name, parameter in inspect.signature(solve_hierarchical).parameters.items():
        if parameter.default is not inspect.Parameter.empty and name != "progress":
            assert f"{name}={parameter.default!r}" in text, name
    assert "default hemicube" in text and "--hierarchical [EPS]" in text
    assert "a twelfth of the scene's largest dimension" in " ".join(words)
    for name in OUTPUTS:
        assert name in text


def test_run_help_says_which_methods_see_occluders(capsys):
    lines = " ".join(help_text(capsys, "run").split())
    for name, cls in METHODS.items():
        start = lines.index(f" {name} ")
        entry = lines[start:lines.index("knobs", start)]
        assert ("sees occluders" in entry) == cls.handles_occlusion, name
        assert ("ignores occluders" in entry) == (not cls.handles_occlusion), name


def test_main_help_names_the_methods_and_solvers(capsys):
    words = help_text(capsys).replace(",", " ").split()
    assert set(METHODS) | set(SOLVERS) <= set(words)
