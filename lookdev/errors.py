"""User-facing errors: the command line prints their message and exits non-zero, with no traceback."""


class LookdevError(Exception):
    """An error caused by the user's input (a file, a parameter, a flag); its message names the problem."""


class ParamError(LookdevError):
    """A parameter value that is malformed or out of its declared range."""


class AssetError(LookdevError):
    """A mesh or environment file that is missing, unreadable or unusable."""


class ShaderError(LookdevError):
    """A shader source that fails to preprocess or compile; the message names the file and line."""
