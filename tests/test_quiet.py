"""Quiet where nothing is wrong: no VTK warning without a display, progress bars that count
what a solver does, MP4 frames the codec takes whole, lessons without the kernel's TCP
warning."""
import os
import subprocess
import sys
import warnings

import numpy as np

from prosim import form_factors, solve
from prosim.lessons import execute
from prosim.materials import Material
from prosim.render.animate import write
from prosim.testing import unit_cube

GLOWING = Material("glow", reflectance=(0.5,) * 3, emission=(1.0,) * 3)


def test_rendering_without_a_display_prints_no_vtk_warning():
    code = ("import prosim\nfrom prosim.testing import unit_cube\n"
            "from prosim.materials import Material\n"
            "p = unit_cube(2, material=Material('g', reflectance=(0.5,) * 3, emission=(1,) * 3))\n"
            "s = prosim.solve(p, prosim.form_factors(p, 'analytic'), 'direct')\n"
            "prosim.render(s, prosim.Camera(eye=(0.5, 0.5, 0.9), target=(0.5, 0.5, 0), up=(0, 1, 0)),"
            " size=(32, 24))\nprint('drawn')\n")
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=300)
    assert done.returncode == 0 and done.stdout.strip() == "drawn", done.stderr
    assert "WARN" not in done.stderr and "X server" not in done.stderr, done.stderr


def test_a_progress_bar_counts_to_the_steps_a_solver_takes(capsys):
    patches = unit_cube(2, material=GLOWING)
    F = form_factors(patches, "analytic")
    solve(patches, F, "direct", progress=True)
    bar = capsys.readouterr().err.replace("\r", "\n").strip().splitlines()[-1]
    assert "1/1" in bar and "10000" not in bar
    solution = solve(patches, F, "jacobi", progress=True)
    bar = capsys.readouterr().err.replace("\r", "\n").strip().splitlines()[-1]
    assert f"{solution.steps}/" in bar and "/10000" not in bar


def test_mp4_frames_are_padded_to_whole_codec_blocks_not_resized(tmp_path, capfd):
    frames = [np.full((30, 40, 3), 40 * k, np.uint8) for k in range(4)]
    path = write(frames, tmp_path / "a.mp4", fps=4)
    assert "resiz" not in capfd.readouterr().err
    import imageio.v3 as iio
    with warnings.catch_warnings():      # ffmpeg is started as a subprocess: no fork of jax
        warnings.filterwarnings("ignore", message="os.fork", category=RuntimeWarning)
        first = iio.imread(path, index=1)
    assert first.shape == (32, 48, 3)                 # padded, at the bottom and right
    assert abs(first[:30, :40].mean() - 40) < 3 and first[30:, :].mean() < 3


def test_a_lesson_runs_without_the_kernels_tcp_warning(tmp_path, capfd):
    lesson = tmp_path / "00_tiny.md"
    lesson.write_text("---\njupytext:\n  text_representation:\n    format_name: myst\n"
                      "kernelspec:\n  name: python3\n  display_name: Python 3\n---\n\n"
                      "# Tiny\n\n```{code-cell} python\nprint(1 + 1)\n```\n")
    execute(lesson)
    err = capfd.readouterr().err
    assert "without encryption" not in err and "WARNING" not in err, err
