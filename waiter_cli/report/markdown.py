"""``waiter report DIR``: every campaign folder under DIR into one report, ``report.md`` and ``report.html``."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from waiter_cli.errors import UserError


def campaign_folders(root: Path) -> list[Path]:
    return sorted(p.parent for p in Path(root).glob("**/summary.json") if (p.parent / "campaign.yaml").exists())


def write_report(root: Path) -> Path:
    root = Path(root)
    if not root.is_dir():
        raise UserError(f"{root}: no such folder")
    folders = campaign_folders(root)
    if not folders:
        raise UserError(f"{root}: no campaign results found (folders with summary.json and campaign.yaml)")
    parts = ["# waiter report", ""]
    for d in folders:
        resolved = yaml.safe_load((d / "campaign.yaml").read_text())
        summary = json.loads((d / "summary.json").read_text())
        c = resolved["campaign"]
        rel = d.relative_to(root)
        parts += [f"## {c['name']}", "",
                  f"kind `{c['kind']}`, profile `{c['profile']}`, scenario `{resolved['scenario']['name']}`, "
                  f"seed {c['seed']}, waiter {resolved.get('waiter_version', '?')}", "",
                  f"**{summary['pass']} pass, {summary['fail']} fail, {summary['error']} error** "
                  f"of {summary['finished']} finished trials ({summary['trials']} planned)", ""]
        table = (d / "table.md").read_text() if (d / "table.md").exists() else ""
        parts += [line for line in table.splitlines() if not line.startswith("# ")] + [""]
        if summary.get("failures"):
            parts += ["Failures:", ""] + [f"- {k} ({v})" for k, v in summary["failures"].items()] + [""]
        for png in sorted((d / "plots").glob("*.png")):
            parts += [f"![{png.stem}]({(rel / 'plots' / png.name).as_posix()})", ""]
    out = root / "report.md"
    text = "\n".join(parts)
    out.write_text(text)
    from waiter_cli.report.render import to_html

    (root / "report.html").write_text(to_html(text, f"waiter report: {root.resolve().name}"))
    return out
