"""The smell model's file: JSON of its fitted numbers, written and read back.

:func:`save_model` writes a :class:`~anchoring.smell.model.SmellModel` as JSON (keys
sorted, so equal models give equal files); :func:`load_model` reads one back and
names the file and what is wrong with it (:class:`SmellModelError`). The format is
in ``anchoring/README.md``. The numbers are rebuilt into numpy here, so reading a
model runs no stored code and does not need scikit-learn.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from anchoring.smell.model import SmellModel

#: What the ``format`` key of a model file says.
FORMAT = "anchorplan-smell-model"
#: The format version this code reads and writes.
VERSION = 1


class SmellModelError(ValueError):
    """A smell model file that is missing, corrupt or does not fit its use."""

    def __init__(self, path: str | Path, problem: str) -> None:
        super().__init__(f"smell model {path}: {problem}")
        self.path = str(path)
        self.problem = problem


def to_json(model: SmellModel) -> dict[str, Any]:
    """Return ``model`` as the plain data of its file."""
    return {
        "format": FORMAT,
        "version": VERSION,
        "features": {
            "channels": list(model.channels),
            "transform": "log",
            "floor": model.floor,
        },
        "classes": list(model.classes),
        "standardise": {"mean": model.mean.tolist(), "scale": model.scale.tolist()},
        "logistic": {"coef": model.coef.tolist(), "intercept": model.intercept},
        "calibration": {
            "method": "sigmoid",
            "a": model.calibration[0],
            "b": model.calibration[1],
            **({"undecided": model.undecided} if model.undecided else {}),
        },
        "novelty": {
            "class_means": model.class_means.tolist(),
            "class_precisions": model.class_precisions.tolist(),
            "threshold": model.threshold,
            **(
                {}
                if model.background_mean is None or model.background_precision is None
                else {
                    "background_mean": model.background_mean.tolist(),
                    "background_precision": model.background_precision.tolist(),
                }
            ),
        },
        **(
            {}
            if model.comparison_margin is None
            else {"comparison": {"log_odds_margin": model.comparison_margin}}
        ),
        "training": dict(model.training),
    }


def _get(data: Mapping[str, Any], path: str) -> Any:
    """Return ``data[a][b]`` for ``path`` ``"a.b"``, naming the missing key."""
    value: Any = data
    for key in path.split("."):
        if not isinstance(value, Mapping) or key not in value:
            raise KeyError(path)
        value = value[key]
    return value


def _optional(data: Mapping[str, Any], path: str) -> np.ndarray | None:
    """Return the array at ``path``, None if the file has none."""
    try:
        return np.array(_get(data, path), dtype=float)
    except KeyError:
        return None


def _margin(data: Mapping[str, Any]) -> float | None:
    """Return the file's comparison margin (log-odds), None if it has none.

    Raises:
        KeyError: If the file has a comparison without a log-odds margin (a
            margin of probabilities, of an older model).
    """
    if "comparison" not in data:
        return None
    return float(_get(data, "comparison.log_odds_margin"))


def from_json(data: object, path: str | Path = "<data>") -> SmellModel:
    """Return the model of a file's plain data.

    Raises:
        SmellModelError: On another format or version, a missing key or bad values.
    """
    if not isinstance(data, Mapping) or data.get("format") != FORMAT:
        raise SmellModelError(path, f'not a smell model (no "format": "{FORMAT}")')
    if data.get("version") != VERSION:
        raise SmellModelError(
            path, f"format version {data.get('version')!r}; this code reads {VERSION}"
        )
    try:
        if _get(data, "features.transform") != "log":
            raise SmellModelError(path, 'features.transform must be "log"')
        if _get(data, "calibration.method") != "sigmoid":
            raise SmellModelError(path, 'calibration.method must be "sigmoid"')
        return SmellModel(
            channels=tuple(_get(data, "features.channels")),
            classes=tuple(_get(data, "classes")),  # type: ignore[arg-type]
            floor=float(_get(data, "features.floor")),
            mean=np.array(_get(data, "standardise.mean"), dtype=float),
            scale=np.array(_get(data, "standardise.scale"), dtype=float),
            coef=np.array(_get(data, "logistic.coef"), dtype=float),
            intercept=float(_get(data, "logistic.intercept")),
            calibration=(
                float(_get(data, "calibration.a")),
                float(_get(data, "calibration.b")),
            ),
            class_means=np.array(_get(data, "novelty.class_means"), dtype=float),
            class_precisions=np.array(
                _get(data, "novelty.class_precisions"), dtype=float
            ),
            threshold=float(_get(data, "novelty.threshold")),
            training=data.get("training", {}),
            background_mean=_optional(data, "novelty.background_mean"),
            background_precision=_optional(data, "novelty.background_precision"),
            undecided=float(data["calibration"].get("undecided", 0.0)),
            comparison_margin=_margin(data),
        )
    except KeyError as error:
        raise SmellModelError(path, f"missing key {error.args[0]!r}") from None
    except (TypeError, ValueError) as error:
        if isinstance(error, SmellModelError):
            raise
        raise SmellModelError(path, f"bad parameters: {error}") from None


def save_model(model: SmellModel, path: str | Path) -> None:
    """Write ``model`` as JSON (keys sorted, so equal models give equal files).

    Raises:
        OSError: If the file cannot be written.
    """
    text = json.dumps(to_json(model), indent=1, sort_keys=True)
    Path(path).write_text(text + "\n", encoding="utf-8")


def load_model(path: str | Path, channels: Sequence[str] | None = None) -> SmellModel:
    """Read a smell model, checking it reads the given feature layout.

    Args:
        path: The JSON file.
        channels: The attribute of each column the caller will pass, in order;
            None accepts the file's layout.

    Raises:
        SmellModelError: If the file is missing or unreadable, is not valid JSON,
            is not a smell model of this version, has bad parameters, or was
            trained on another feature layout (naming the file and the problem).
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SmellModelError(path, "no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise SmellModelError(path, f"cannot be read: {error}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise SmellModelError(path, f"not valid JSON ({error})") from None
    model = from_json(data, path)
    if channels is not None and tuple(channels) != model.channels:
        raise SmellModelError(
            path,
            f"trained on channels {list(model.channels)}, "
            f"but the readings have {list(channels)}",
        )
    return model
