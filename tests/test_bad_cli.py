"""The command line's door: every bad option is one line naming it (status 2), found before
a scene is loaded or a folder made; a traceback only for bugs."""
import pytest

from prosim.cli import main

CASES = [
    # run: names and numbers
    ("run --method nope", "unknown form-factor method 'nope'"),
    ("run --solver multigrid", "unknown solver 'multigrid'"),
    ("run -k resolution=3", "hemicube: resolution is 3; give an even integer from 2 to 2048"),
    ("run -k resolution=1000000000", "hemicube: resolution is 1000000000"),
    ("run -k resolution=32.0", "hemicube: resolution is 32.0"),
    ("run -k resolution=nan", "-k resolution=nan is not a finite number"),
    ("run -k sample_order=-1", "hemicube: sample_order is -1"),
    ("run -k rotate=maybe", "hemicube: rotate is 'maybe'; give True or False"),
    ("run -k seed=-4", "hemicube: seed is -4"),
    ("run -k colour=red", "method 'hemicube' has no knob 'colour'; its knobs: resolution"),
    ("run --method nusselt -k points=1000000", "nusselt: points is 1000000"),
    ("run --method nusselt -k rays=0", "nusselt: rays is 0"),
    ("run --method raycast -k estimator=best", "raycast: estimator is 'best'; give one of"),
    ("run --method nishita -k order=17", "nishita: order is 17"),
    ("run --method nishita -k side=left", "nishita: side is 'left'"),
    ("run --method analytic -k tol=0.5", "analytic: tol is 0.5"),
    ("run --method hybrid -k switch_ratio=-1", "hybrid: switch_ratio is -1"),
    ("run --max-steps 0", "run: max_steps is 0; give an integer from 1"),
    ("run --max-steps -5", "run: max_steps is -5"),
    ("run --max-steps 10000000000", "run: max_steps is 10000000000"),
    ("run --patch-size nan", "--patch-size is nan; give a finite number"),
    ("run --patch-size inf", "--patch-size is inf"),
    ("run --patch-size -1", "run: patch_size is -1.0"),
    ("run --patch-size 0", "run: patch_size is 0.0"),
    ("run --patch-size 1e9", "run: patch_size is 1000000000.0"),
    ("run --adaptive nan", "--adaptive is nan"),
    ("run --adaptive -0.1", "run: adaptive is -0.1"),
    ("run --adaptive 5", "run: adaptive is 5.0"),
    ("run --budget inf", "--budget is inf"),
    ("run --budget 0", "run: budget is 0.0"),
    ("run --accuracy -1", "run: accuracy is -1.0"),
    ("run --accuracy nan", "--accuracy is nan"),
    ("run --criterion rms", "--criterion rms says how --adaptive refines"),
    ("run --budget 10 --method hemicube", "--budget and --accuracy choose the method"),
    ("run --accuracy 0.01 -k resolution=16", "--budget and --accuracy choose the method"),
    # scene parameters
    ("run -p height", "-p 'height' must look like name=value"),
    ("run -p =3", "-p '=3' must look like name=value"),
    ("run -p 3d=1", "-p '3d=1' must look like name=value"),
    ("run -p height=nan", "-p height=nan is not a finite number"),
    ("run -p height=-inf", "-p height=-inf is not a finite number"),
    ("run -p a=1 -p a=2", "-p a is given twice"),
    ("info -p width=inf", "-p width=inf is not a finite number"),
    ("info --patch-size nan", "--patch-size is nan; give a positive patch edge"),
    ("info --patch-size -2", "--patch-size is -2.0; give a positive patch edge"),
    # scenes that are not there
    ("info no_such_scene", "unknown scene 'no_such_scene'"),
    ("info rooom", "Did you mean 'room'?"),
    ("info /nonexistent/scene.toml", "scene file '/nonexistent/scene.toml' does not exist"),
    ("info /nonexistent/scene.py", "scene file '/nonexistent/scene.py' does not exist"),
    # pictures
    ("preview --width 0 -o {tmp}/p.png", "picture width is 0"),
    ("preview --width 100000 -o {tmp}/p.png", "picture width is 100000"),
    ("preview --height -1 -o {tmp}/p.png", "picture height is -1"),
    # form factors
    ("formfactors -k resolution=7 -o {tmp}/F", "hemicube: resolution is 7"),
    ("formfactors --method nope -o {tmp}/F", "unknown form-factor method 'nope'"),
    ("formfactors -k samples=4 -o {tmp}/F", "'hemicube' has no knob 'samples'"),
    # design
    ("design --resolution 3 --out {tmp}/d", "resolution is 3"),
    ("design --at-least floor=bright --out {tmp}/d", "--at-least 'floor=bright': 'bright' is not"),
    ("design --at-least floor=nan --out {tmp}/d", "--at-least 'floor=nan': 'nan' is not"),
    ("design --uniformity floor=-1 --out {tmp}/d", "--uniformity 'floor=-1': '-1' is not"),
    ("design --at-least floor --out {tmp}/d", "--at-least 'floor' must look like part=value"),
    # lessons: --readme writes every lesson's quick runtime, so it runs them all
    ("lessons run 01 --readme", "give it to 'run', with no names and PROSIM_QUICK=1"),
    ("lessons copies --readme --out {tmp}/c", "give it to 'run', with no names"),
]


@pytest.mark.parametrize("argv, message", CASES, ids=[c[0] for c in CASES])
def test_a_bad_option_is_one_line_naming_it_before_any_work(argv, message, tmp_path, capsys,
                                                            monkeypatch):
    import prosim.scene.loader as loader

    def no_scene(*args, **kwargs):
        raise AssertionError("a scene was loaded before the options were checked")

    scene_named = " info " in f" {argv} " and ("scene" in argv or "rooom" in argv)
    if not scene_named:                 # the options must be refused before any scene is read
        monkeypatch.setattr(loader, "load_environment", no_scene)
    status = main(argv.format(tmp=tmp_path).split())
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.startswith("prosim: error: ") and err.count("\n") == 1, err
    assert message in err, err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []          # nothing written, no folder made


def test_the_door_holds_many_bad_options():
    assert len(CASES) >= 50


def test_lessons_readme_outside_quick_mode_is_refused_before_any_lesson_runs(monkeypatch,
                                                                             capsys):
    import prosim.cli as cli

    monkeypatch.delenv("PROSIM_QUICK", raising=False)
    monkeypatch.setattr(cli, "execute", lambda *a, **k: pytest.fail("a lesson ran"))
    assert main(["lessons", "run", "--readme"]) == 2
    assert "PROSIM_QUICK=1" in capsys.readouterr().err
