"""Exceptions of the model layer: each a ``ValueError`` whose message names the cause."""


class ModelError(ValueError):
    """Root of every error the model layer raises."""


class ConfigError(ModelError):
    """A configuration file or mapping is malformed: the message names file, key and reason."""


class StabilityError(ModelError):
    """The requested integrator and step cannot integrate the model stably."""


class RoadError(ModelError):
    """A road profile is malformed: the message names the field or line at fault."""
