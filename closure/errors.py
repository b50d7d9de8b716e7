"""Every exception closure raises on purpose, under one root (docs/design.md, section "Errors").

ClosureError          root: ``except closure.ClosureError`` catches all of them.
  InvalidGrasp        a grasp (points, normals, friction) or a file of grasps is not valid input;
                      a ``ValueError`` too. The message names the argument, the contact index and
                      the value, and says what would be valid.
    FileError         a file (case file, campaign log, grasp file, mesh) is not what it claims
                      to be: the message names the file and the field.
  InvalidArgument     an option is not valid (a kernel, method or family name, a count, a
                      campaign folder); a ``ValueError`` too.
  MissingExtra        a feature needs an optional dependency that is not installed (plots need
                      ``closure[plot]``, meshes ``closure[mesh]``); an ``ImportError`` too.
  ExactnessLimit      closure found exact evidence for neither answer (a 3-D collinear grasp
                      beyond the exact procedures; never seen in the committed campaigns); a
                      ``RuntimeError`` too, so that it is never mistaken for bad input.
"""

__all__ = ["ClosureError", "InvalidGrasp", "FileError", "InvalidArgument", "MissingExtra", "ExactnessLimit",
           "import_extra"]


class ClosureError(Exception):
    """Root of closure's exceptions."""


class InvalidGrasp(ClosureError, ValueError):
    """Bad input: the message names the argument, the contact and the value."""


class FileError(InvalidGrasp):
    """A file that is not what it claims to be (one-line message naming the file and the field)."""


class InvalidArgument(ClosureError, ValueError):
    """A bad option (not a bad grasp): the message names the option, its value and the choices."""


class ExactnessLimit(ClosureError, RuntimeError):
    """closure found no exact evidence for either answer (see `closure.core.collinear`)."""


class MissingExtra(ClosureError, ImportError):
    """An optional dependency is missing: the message names the feature and the extra to install."""


#: optional dependency -> the extra of pyproject.toml that installs it
EXTRAS = {"matplotlib": "plot", "mpl_toolkits": "plot", "trimesh": "mesh", "rtree": "mesh", "networkx": "mesh",
          "distributed": "dask"}


def import_extra(module: str, feature: str):
    """``import module`` for `feature`, or MissingExtra naming the extra that installs it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        extra = EXTRAS.get(module.split(".")[0], "all")
        raise MissingExtra(f"{feature} needs {module.split('.')[0]}, which is not installed: "
                           f"pip install 'closure[{extra}]' (or 'closure[all]')") from exc
