"""The calibration's picture for a person: every corner used over one of the views, coloured by view, and each
corner's reprojection error as an arrow, magnified so the largest is easy to see (the scale is written on it)."""
from __future__ import annotations

import cv2
import numpy as np

from .solve import COVERAGE_CELLS, Calibration


def draw(c: Calibration, background: np.ndarray | None) -> np.ndarray:
    """A BGR image of c's size: the corners and their errors over background (a grey view; None: plain grey)."""
    if background is None:
        background = np.full((c.height, c.width), 128, np.uint8)
    canvas = cv2.cvtColor((0.45 * background + 70).astype(np.uint8), cv2.COLOR_GRAY2BGR)
    errors = [np.linalg.norm(p - m, axis=1) for m, p in c.residuals]
    largest = max(float(e.max()) for e in errors) if errors else 0.0
    gain = 25.0 / largest if largest > 0 else 1.0
    cell_w, cell_h = c.width / COVERAGE_CELLS, c.height / COVERAGE_CELLS
    for x in range(1, COVERAGE_CELLS):
        cv2.line(canvas, (round(x * cell_w), 0), (round(x * cell_w), c.height), (90, 90, 90), 1)
    for y in range(1, COVERAGE_CELLS):
        cv2.line(canvas, (0, round(y * cell_h)), (c.width, round(y * cell_h)), (90, 90, 90), 1)
    for k, (measured, projected) in enumerate(c.residuals):
        hue = int(180 * k / max(len(c.residuals), 1))
        colour = cv2.cvtColor(np.uint8([[[hue, 220, 255]]]), cv2.COLOR_HSV2BGR)[0, 0].tolist()
        for m, p in zip(measured, projected):
            start = (round(float(m[0])), round(float(m[1])))
            end = (round(float(m[0] + gain * (p[0] - m[0]))), round(float(m[1] + gain * (p[1] - m[1]))))
            cv2.circle(canvas, start, 2, colour, -1, cv2.LINE_AA)
            cv2.arrowedLine(canvas, start, end, colour, 1, cv2.LINE_AA, tipLength=0.3)
    lines = [f'{len(c.residuals)} views, RMS {c.rms:.3f} px, largest error {largest:.2f} px',
             f'arrows x{gain:.0f}: to where the calibration puts each corner; corners cover '
             f'{100 * c.coverage:.0f} % of the cells']
    lines += [f'warning: {w}' for w in c.warnings]
    cv2.rectangle(canvas, (0, 0), (c.width, 8 + 16 * len(lines)), (30, 30, 30), -1)
    for i, text in enumerate(lines):
        cv2.putText(canvas, text, (8, 18 + 16 * i), cv2.FONT_HERSHEY_SIMPLEX, 0.42,
                    (80, 80, 255) if text.startswith('warning') else (255, 255, 255), 1, cv2.LINE_AA)
    return canvas
