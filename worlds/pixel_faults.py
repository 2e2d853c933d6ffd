"""The segmentation fault knobs on the pixel detector's regions.

The pixel segmenter makes these faults by itself (touching look-alikes merge,
an occluder splits, scenery is taken for an object); the knobs of
:class:`worlds.faults.Faults` add more on top, as
:mod:`worlds.detector_faults` does for the oracle, on the classified regions of
one image before they are measured:

- **confusion**: a region of another class fires the requested detector;
- **merge**: two regions of the requested class whose boxes are at most
  :data:`worlds.detector_faults.ADJACENT_PX` apart and whose mean colours
  differ by at most :data:`worlds.detector_faults.LOOK_ALIKE_RGB` become one;
- **split**: a vertical strip (a sixth of the region's width, at least 2 px)
  hides part of a region and leaves two.

Every draw comes from the faults' generator in a fixed order (one per region of
another class, one per adjacent look-alike pair, two per region of the class),
and a zero rate draws nothing.
"""

from __future__ import annotations

import numpy as np

from worlds.classifier import NONE
from worlds.detector_faults import ADJACENT_PX, LOOK_ALIKE_RGB
from worlds.faults import Faults

#: The class of a region folded into another by a merge (never measured).
MERGED = "merged"


def corrupt_regions(
    labels: np.ndarray,
    classes: list[str],
    stats: dict[str, np.ndarray],
    category: str,
    faults: Faults,
    rng: np.random.Generator,
) -> tuple[np.ndarray, list[str]]:
    """Return the region labels and classes with the confusion, merge and split.

    Args:
        labels: Region index per pixel (H×W).
        classes: Each region's class.
        stats: The regions' summary (boxes, mean colours).
        category: The requested class.
        faults: The fault rates.
        rng: The faults' generator.
    """
    classes = list(classes)
    if faults.confusion:
        others = [i for i, c in enumerate(classes) if c not in (NONE, category)]
        fired = rng.random(len(others)) < faults.confusion
        for i, hit in zip(others, fired, strict=True):
            if hit:
                classes[i] = category
    boxes = stats["bbox"]
    colours = stats["rgb"] / 255.0
    if faults.merge:
        labels = labels.copy()
        mine = [i for i, c in enumerate(classes) if c == category]
        merged: set[int] = set()
        for a, i in enumerate(mine):
            for j in mine[a + 1 :]:
                gap_u = max(boxes[i][0], boxes[j][0]) - min(boxes[i][2], boxes[j][2])
                gap_v = max(boxes[i][1], boxes[j][1]) - min(boxes[i][3], boxes[j][3])
                if max(gap_u, gap_v) > ADJACENT_PX:
                    continue
                if float(np.linalg.norm(colours[i] - colours[j])) > LOOK_ALIKE_RGB:
                    continue
                if rng.random() < faults.merge and not {i, j} & merged:
                    labels[labels == j] = i
                    classes[j] = MERGED
                    merged |= {i, j}
    if faults.split:
        mine = [i for i, c in enumerate(classes) if c == category]
        draws = rng.random(len(mine))
        columns = rng.random(len(mine))
        labels = labels.copy()
        cols = np.arange(labels.shape[1])[None, :]
        for k, i in enumerate(mine):
            u0, u1 = int(boxes[i][0]), int(boxes[i][2])
            if draws[k] >= faults.split or u1 - u0 < 5:
                continue
            width = u1 - u0 + 1
            strip = max(2, width // 6)
            start = u0 + width // 3 + int(columns[k] * max(1, width // 3 - strip))
            region = labels == i
            labels[region & (cols >= start) & (cols < start + strip)] = -1
            labels[region & (cols >= start + strip)] = len(classes)
            classes.append(category)
    return labels, classes
