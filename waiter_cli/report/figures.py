"""Matplotlib, headless and imported only when a figure is drawn; one way to save figures."""

from __future__ import annotations

from pathlib import Path

DPI = 110


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path, metadata: dict | None = None) -> Path:
    """Lay out, write at the project's resolution (with the PNG ``metadata``) and free a figure;
    returns the path."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=DPI, metadata=metadata)
    plt.close(fig)
    return Path(path)
