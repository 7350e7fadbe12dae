"""The one error a scene file can raise: plain words naming the file, the
field and the value."""

from __future__ import annotations


class SceneError(ValueError):
    """A scene file (or scene name) could not be loaded.

    The message is plain words, one line per problem, each naming the file,
    the field path (e.g. ``obstacles[2].size``) and the offending value.
    ``file`` is the label of the file (or ``None``), ``problems`` the list of
    individual problem lines without the file prefix.
    """

    def __init__(self, message: str, *, file: str | None = None, problems: list[str] | None = None):
        self.file = file
        self.problems = list(problems) if problems is not None else [message]
        if file is not None:
            message = "\n".join(f"{file}: {p}" for p in self.problems)
        super().__init__(message)
