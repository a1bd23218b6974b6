"""The one error a bad config raises, at the bottom of the config package so every check can."""


class ConfigError(ValueError):
    """A config value is invalid; the message names the offending key and value."""
