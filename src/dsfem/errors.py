"""The errors dsfem raises on purpose (layer 0: imports nothing of dsfem). The CLI shows an
InputError's one-line message and exits with code 2; anything else is a bug."""


class InputError(ValueError):
    """Bad input from the user (a config, an option, a model outside its domain): the CLI
    shows its one-line message and exits with code 2."""


class ConfigError(InputError):
    """An invalid configuration. The message is always a single line."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).splitlines()))
