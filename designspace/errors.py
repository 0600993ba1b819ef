"""Error types. Every user-facing error is one line that names the place (file, row, column or
field)."""


class DesignspaceError(Exception):
    """Base class: the CLI prints ``str(err)`` on one line to stderr and exits non-zero."""


class CatalogError(DesignspaceError):
    """A catalogue file is missing, malformed or fails validation."""


class DesignError(DesignspaceError):
    """A design or requirements file is missing a field, has a bad value or names an unknown
    part."""


class LogError(DesignspaceError):
    """A rig log (CSV + YAML sidecar) violates the log contract."""


class ParameterError(DesignspaceError, ValueError):
    """A model parameter is outside its physical range."""


class OutputError(DesignspaceError):
    """An output path cannot be written safely (folder, device, missing parent, no permission)."""


class SearchError(DesignspaceError):
    """A study or storage problem: unreachable server, unknown study, inconsistent settings."""
