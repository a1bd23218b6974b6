"""Where every figure of the workflow is written: PNG and PDF, atomically, with matplotlib's
Agg backend and its bundled DejaVu fonts (nothing is downloaded)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from vtd3.jobs import atomic_path  # noqa: E402


def save(fig: Figure, png: str | Path, pdf: str | Path | None = None) -> None:
    """Write `png` and `pdf` (by default the PDF beside it), each atomically, then close the
    figure. Every figure of the workflow is written here."""
    png = Path(png)
    pdf = png.with_suffix(".pdf") if pdf is None else Path(pdf)
    for path, fmt in ((png, "png"), (pdf, "pdf")):
        with atomic_path(path) as tmp:
            # No creation date in the PDF, so a rerun with the same data gives the same file.
            meta = {"CreationDate": None} if fmt == "pdf" else {}
            fig.savefig(tmp, format=fmt, dpi=150, bbox_inches="tight", metadata=meta)
    plt.close(fig)
