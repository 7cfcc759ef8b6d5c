"""A form-factor method and knobs for a time budget or an accuracy, from the measured trade.

``prosim run --budget SECONDS`` and ``--accuracy TOL`` call :func:`choose`. It reads
``calibration.json`` (beside this file), made by :func:`calibrate` from ``prosim compare``
runs on calibration scenes and the exponents of ``prosim bench scaling``:

- the **error** of a setting is the largest RMS radiosity error it had on the calibration
  scenes (luminance over near-white, against each scene's reference): a scene unlike them
  may do better or worse, and the report says which scenes these were;
- its **time** on n patches is predicted from each calibration scene's seconds times
  (n / that scene's patches)^p, the largest of them, p the fitted exponent of its method's
  ``cost_family`` (methods that cast from each patch: the hemicube's; those that integrate
  every pair: analytic's), times this machine's speed against the calibration's (a
  hemicube on a small cube, timed now and then).

Only registered methods are offered: a calibrated setting of a method no longer registered
is skipped, and a registered method with no calibrated setting is not offered.

``--accuracy`` takes the setting predicted fastest among those whose error is within TOL;
``--budget`` the most accurate among those predicted to finish their form factors in time.
"""
from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

from .errors import ProsimError
from .files import write_text
from .formfactors import METHODS, get_method
from .testing import unit_cube

CALIBRATION = Path(__file__).with_name("calibration.json")


@dataclasses.dataclass(frozen=True)
class Choice:
    """What :func:`choose` picked, with its predicted seconds, its calibration error and
    the sentence that says why (for the report)."""
    method: str
    knobs: dict
    seconds: float
    error: float
    reason: str


def speed_probe() -> float:
    """Seconds for a hemicube (resolution 32) on the cube around a cube of 270 patches: the
    best of three, so that a busy moment does not count."""
    patches, method = unit_cube(6, inner=0.5), get_method("hemicube", resolution=32)
    times = []
    for _ in range(3):
        start = time.perf_counter()
        method.matrix(patches)
        times.append(time.perf_counter() - start)
    return min(times)


def calibrate(results: list, exponents: dict, out=CALIBRATION) -> dict:
    """Write the calibration from ``prosim compare`` results (paths of results.json) and the
    scaling exponents (``{"hemicube": p, "analytic": p}``); returns it."""
    scenes, settings = [], {}
    for path in results:
        summary = json.loads(Path(path).read_text())
        scenes.append({"scene": summary["scene"], "patches": summary["patches"],
                       "reference own error": summary["reference"]["own_rms_error"]})
        for trial in summary["trials"]:
            if trial["sweep"] != "form factors" or trial["rms"] is None:
                continue
            key = json.dumps([trial["name"], trial["knobs"]], sort_keys=True)
            entry = settings.setdefault(key, {"method": trial["name"], "knobs": trial["knobs"],
                                              "error": 0.0, "seconds": {}})
            entry["error"] = max(entry["error"], trial["rms"])
            entry["seconds"][summary["scene"]] = trial["seconds"]
    complete = [s for s in settings.values() if len(s["seconds"]) == len(scenes)]
    calibration = {"made": time.strftime("%Y-%m-%d"), "speed probe seconds": speed_probe(),
                   "scenes": scenes, "exponents": exponents, "settings": complete}
    write_text(out, json.dumps(calibration, indent=1))
    return calibration


def cost_family(method: str) -> str:
    """The family whose fitted exponent a registered method's time follows (its
    ``cost_family``: a key of the calibration's ``exponents``)."""
    if method not in METHODS:
        raise ProsimError(f"{method!r} is not a registered form-factor method; the registered "
                          f"ones: {', '.join(METHODS)}")
    return METHODS[method].cost_family


def load(path=CALIBRATION) -> dict:
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise ProsimError(f"the calibration of the speed/accuracy trade ({path}) cannot be "
                          f"read ({exc}); make it with prosim.trade.calibrate") from exc


def choose(patches: int, budget: float | None = None, accuracy: float | None = None,
           calibration: dict | None = None, speed: float | None = None) -> Choice:
    """The setting for ``patches`` patches within ``budget`` seconds, or reaching RMS error
    ``accuracy`` (exactly one of them).

    ``speed``: this machine's speed probe in seconds (default: measured now).
    """
    if (budget is None) == (accuracy is None):
        raise ProsimError("give a time budget or an accuracy, one of them")
    for value, what in ((budget, "budget"), (accuracy, "accuracy")):
        if value is not None and not (isinstance(value, (int, float)) and value > 0):
            raise ProsimError(f"the {what} is {value!r}; give a positive number "
                              f"({'seconds' if what == 'budget' else 'an RMS error, e.g. 0.02'})")
    calibration = load() if calibration is None else calibration
    speed = speed_probe() if speed is None else speed
    factor = speed / calibration["speed probe seconds"]
    scenes = {s["scene"]: s["patches"] for s in calibration["scenes"]}

    def predicted(setting):
        family, exponents = cost_family(setting["method"]), calibration["exponents"]
        if family not in exponents:
            raise ProsimError(f"{setting['method']}'s cost family {family!r} has no exponent "
                              f"in the calibration (it has {', '.join(exponents)})")
        p = exponents[family]
        return factor * max(seconds * (patches / scenes[scene]) ** p
                            for scene, seconds in setting["seconds"].items())

    options = [(predicted(s), s["error"], s) for s in calibration["settings"]
               if s["method"] in METHODS]
    if not options:
        raise ProsimError("the calibration has no setting of a registered form-factor method; "
                          "make it again with prosim.trade.calibrate")
    where = (f"the calibration on {', '.join(f'{k} ({v} patches)' for k, v in scenes.items())}"
             f", this machine {factor:.2f}x its time")
    if accuracy is not None:
        fit = [o for o in options if o[1] <= accuracy]
        if not fit:
            best = min(options, key=lambda o: o[1])
            raise ProsimError(f"no setting reaches an RMS error of {accuracy:g} on {where}; the "
                              f"most accurate, {_label(best[2])}, had {best[1]:.2g}")
        seconds, error, setting = min(fit, key=lambda o: o[0])
        why = f"the fastest with RMS error <= {accuracy:g}"
    else:
        fit = [o for o in options if o[0] <= budget]
        if not fit:
            fastest = min(options, key=lambda o: o[0])
            raise ProsimError(f"nothing fits {budget:g} s for {patches} patches on {where}; the "
                              f"fastest, {_label(fastest[2])}, needs about {fastest[0]:.0f} s. "
                              "Give more time or mesh coarser (--patch-size)")
        seconds, error, setting = min(fit, key=lambda o: (o[1], o[0]))
        why = f"the most accurate predicted within {budget:g} s"
    reason = (f"{_label(setting)}: {why} ({where}): predicted {seconds:.1f} s for {patches} "
              f"patches, RMS error {error:.2g} there")
    return Choice(setting["method"], dict(setting["knobs"]), seconds, error, reason)


def _label(setting) -> str:
    knobs = ", ".join(f"{k}={v}" for k, v in setting["knobs"].items())
    return f"{setting['method']} {knobs}".strip()
