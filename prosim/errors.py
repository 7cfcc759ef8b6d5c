"""Errors PROSIM raises for bad input: each names the object, the value and the fix."""


class ProsimError(Exception):
    """Base class of every error PROSIM raises on purpose."""


class MaterialError(ProsimError, ValueError):
    """A material value is out of its physical range."""


class SceneError(ProsimError, ValueError):
    """A scene cannot be built: bad script, bad solid, open environment, no emitter, ..."""


class SceneFileError(SceneError):
    """A plain-text (TOML) scene file is malformed; the message starts with ``file:line``."""


class MeshError(ProsimError, ValueError):
    """Patches cannot be made: degenerate polygons, an open patch mesh, bad parameters."""


class FormFactorError(ProsimError):
    """A form-factor method was asked for something it cannot do, or form factors are
    malformed (a matrix of the wrong shape)."""


class SolverError(ProsimError):
    """A solver cannot solve the problem it was given."""


class RenderError(ProsimError, ValueError):
    """A picture cannot be drawn as asked: a bad size, camera, shading or quantity."""


class FileError(ProsimError, ValueError):
    """A file PROSIM reads is missing, truncated, corrupt, of another kind, or does not match
    what it should belong to."""


class MemoryShortError(ProsimError, MemoryError):
    """What a step would allocate cannot fit in the machine's memory and swap."""
