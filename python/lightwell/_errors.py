"""lightwell's exceptions."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: a scene, model, photometry or weather file, or a document, that lightwell cannot use.

    ``str(error)`` is the whole message; its parts are attributes:

    - ``file``: the file (or document) at fault;
    - ``where``: the place in it, a line ("line 12, column 5") or a JSON path ("/materials/wall/diffuse"),
      or "" when the whole file is at fault;
    - ``reason``: what is wrong.
    """

    def __init__(self, message: str, file: str = "", where: str = "", reason: str = "") -> None:
        super().__init__(message)
        self.file = file
        self.where = where
        self.reason = reason or message

    def __reduce__(self):  # picklable, for multiprocessing
        return (type(self), (str(self), self.file, self.where, self.reason))
