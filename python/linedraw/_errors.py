"""linedraw's exceptions (raised by the extension module, which imports them from here)."""


class LinedrawError(Exception):
    """Base class of every exception linedraw raises on purpose."""


class LoadError(LinedrawError, OSError):
    """A mesh file could not be read or parsed, or batch inputs name no model; the message
    names the file and, for a parse error, the line or element."""


class ParamError(LinedrawError, ValueError):
    """An option is unknown or out of range; the message names the option."""


class ViewError(LinedrawError, ValueError):
    """A camera or view set is invalid (eye at the target, up along the view, not finite)."""
