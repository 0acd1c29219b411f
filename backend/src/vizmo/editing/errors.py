"""The error of an edit that does not fit what it edits."""


class EditError(ValueError):
    """An edit that names what is not there, or gives values of the wrong shape."""
