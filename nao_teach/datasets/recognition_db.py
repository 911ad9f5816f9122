"""The recognition database file of paper §2.4 (JSON), for :mod:`nao_teach.perception.vision`.

The perception layer is pure (DESIGN.md §2: no files); its database is a plain
:class:`~nao_teach.perception.vision.RecognitionDB` turned to and from a dict by
``db_to_dict``/``db_from_dict``. Reading and writing the file lives here.
"""

from __future__ import annotations

import json
import os

from nao_teach.perception.vision import RecognitionDB, db_from_dict, db_to_dict

__all__ = ["save_db", "load_db"]


def save_db(db: RecognitionDB, path: str | os.PathLike) -> None:
    """Write the recognition database to a JSON file at ``path``."""
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(db_to_dict(db), fh, indent=1)


def load_db(path: str | os.PathLike) -> RecognitionDB:
    """Read a recognition database written by :func:`save_db`.

    Raises
    ------
    ValueError
        Naming the file and the field when the file is not a recognition database.
    """
    src = os.fspath(path)
    try:
        with open(src, encoding="utf-8") as fh:
            raw = json.load(fh)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{src}: cannot read a recognition database ({exc})") from None
    return db_from_dict(raw, src)
