"""StudyError, the one exception for a study-file problem, and the helpers that raise it."""

from __future__ import annotations

from helidyn.config.loader import printable, shown


class StudyError(ValueError):
    """A study-file problem, naming the file, the key, the value and what is allowed."""

    def __init__(self, file, key, value=None, allowed="", *, has_value=True):
        self.file, self.key, self.value, self.allowed = file, key, value, allowed
        where = f"{printable(file)}: " if file else ""
        val = f" = {shown(value)}" if has_value else ""
        super().__init__(f"{where}{printable(key)}{val}: {allowed}")


def _missing(file, key, allowed):
    return StudyError(file, key, allowed=allowed, has_value=False)


def _check_keys(file, prefix, table, allowed):
    for k in table:
        if k not in allowed:
            raise StudyError(
                file, f"{prefix}.{k}" if prefix else k, table[k], "unknown key; allowed: " + ", ".join(allowed)
            )
