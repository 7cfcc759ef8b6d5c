"""The lessons' sliders (prosim.controls.play): the first drawing is shown at once, as the
cell's own output, and a slider that moves draws again with its new value."""
import ipywidgets
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from prosim.controls import play  # noqa: E402


def test_the_first_drawing_is_the_cells_output_and_a_slider_draws_again(capsys):
    calls = []

    def draw(rho, n):
        calls.append((rho, n))
        return f"steps at rho {rho}: {n * 2}"

    rho = ipywidgets.FloatSlider(value=0.8, min=0.1, max=0.99, step=0.01)
    n = ipywidgets.IntSlider(value=3, min=1, max=10)
    first = play(draw, rho=rho, n=n)
    assert first == "steps at rho 0.8: 6" and calls == [(0.8, 3)]
    assert "steps at rho 0.8: 6" in capsys.readouterr().out     # without a front end too
    rho.value = 0.5
    n.value = 4
    assert calls == [(0.8, 3), (0.5, 3), (0.5, 4)]


def test_a_figure_is_shown_once_and_closed():
    def draw(k):
        figure, axis = plt.subplots()
        axis.plot([0, k], [0, k])
        return figure

    before = len(plt.get_fignums())
    figure = play(draw, k=ipywidgets.IntSlider(value=2, min=1, max=5))
    assert figure.axes[0].lines[0].get_xdata()[-1] == 2         # drawn at the slider's value
    assert len(plt.get_fignums()) == before                      # and closed: not shown twice


def test_a_value_that_is_no_slider_is_named_with_the_fix():
    import pytest

    from prosim.errors import ProsimError

    with pytest.raises(ProsimError, match=r"rho=0.5 is not a slider.*FloatSlider\(value=0.5"):
        play(lambda rho: str(rho), rho=0.5)
