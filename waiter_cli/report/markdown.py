"""``waiter report DIR``: every campaign folder under DIR into one document, written as
``report.md`` and ``report.html``."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from waiter_cli.errors import UserError
from waiter_cli.report.table import Block, Bullets, Heading, Image, Paragraph, from_dict


def campaign_folders(root: Path) -> list[Path]:
    return sorted(p.parent for p in Path(root).glob("**/summary.json") if (p.parent / "campaign.yaml").exists())


def campaign_tables(d: Path, rel: Path) -> list[Block]:
    """The folder's tables from tables.json, without their title and one heading level down;
    for older results (no tables.json) a paragraph pointing to table.md."""
    path = d / "tables.json"
    if not path.exists():
        if (d / "table.md").exists():
            md = (rel / "table.md").as_posix()
            return [Paragraph(f"No `tables.json` in this folder (written by an older waiter); "
                              f"its tables are in [{md}]({md}).")]
        return [Paragraph("No tables in this folder (neither `tables.json` nor `table.md`).")]
    out: list[Block] = []
    for b in from_dict(json.loads(path.read_text())):
        if isinstance(b, Heading):
            if b.level <= 1:
                continue
            b = Heading(b.text, b.level + 1)
        out.append(b)
    return out


def campaign_section(d: Path, rel: Path) -> list[Block]:
    """One campaign: heading, provenance, counts, tables, failures and plots."""
    resolved = yaml.safe_load((d / "campaign.yaml").read_text())
    summary = json.loads((d / "summary.json").read_text())
    c = resolved["campaign"]
    doc: list[Block] = [
        Heading(c["name"], 2),
        Paragraph(f"kind `{c['kind']}`, profile `{c['profile']}`, scenario `{resolved['scenario']['name']}`, "
                  f"seed {c['seed']}, waiter {resolved.get('waiter_version', '?')}"),
        Paragraph(f"**{summary['pass']} pass, {summary['fail']} fail, {summary['error']} error** "
                  f"of {summary['finished']} finished trials ({summary['trials']} planned)"),
        *campaign_tables(d, rel)]
    if summary.get("failures"):
        doc += [Paragraph("Failures:"), Bullets([f"{k} ({v})" for k, v in summary["failures"].items()])]
    doc += [Image((rel / "plots" / png.name).as_posix(), png.stem) for png in sorted((d / "plots").glob("*.png"))]
    return doc


def write_report(root: Path) -> Path:
    root = Path(root)
    if not root.is_dir():
        raise UserError(f"{root}: no such folder")
    folders = campaign_folders(root)
    if not folders:
        raise UserError(f"{root}: no campaign results found (folders with summary.json and campaign.yaml)")
    doc: list[Block] = [Heading("waiter report", 1)]
    for d in folders:
        doc += campaign_section(d, d.relative_to(root))
    from waiter_cli.report.render import to_html, to_markdown

    out = root / "report.md"
    out.write_text(to_markdown(doc))
    (root / "report.html").write_text(to_html(doc, f"waiter report: {root.resolve().name}"))
    return out
