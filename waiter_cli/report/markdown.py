"""``waiter report DIR``: every campaign folder under DIR (found by its campaign.yaml) into one
document, written as ``report.md`` and a self-contained ``report.html`` (images embedded).

The document opens with the overview against the thesis (:mod:`waiter_cli.report.overview`),
then one section per thesis table in table order, each campaign with its tables, plots, a link
to its trials.csv and its provenance, then "Other campaigns" (kinds that are no thesis table),
then "Sweeps": each sweep's comparison (:mod:`waiter_cli.report.sweeps`) and its variants.
A sweep's variants never stand in for a thesis table's campaigns (nor appear among them).
The overview's pass rates are also drawn (``report_overview.png``, :mod:`waiter_cli.report.overview_plot`);
each plot has its sentence (:mod:`waiter_cli.report.captions`); recorded trials get clips
(:mod:`waiter_cli.report.clips`: linked MP4s, rendered by the ``render`` a caller passes).
"""

from __future__ import annotations

from datetime import datetime, timezone
from pathlib import Path

from waiter_cli.errors import UserError
from waiter_cli.report.clips import Render, clip_blocks
from waiter_cli.report.folders import Campaign, find_campaigns
from waiter_cli.report.table import MISSING, Block, Bullets, Heading, Image, Paragraph, Table, from_dict


def campaign_tables(c: Campaign) -> list[Block]:
    """The folder's tables from tables.json, without their title and one heading level down;
    for older results (no tables.json) a paragraph pointing to table.md."""
    if c.tables is None:
        if (c.path / "table.md").exists():
            md = (c.rel / "table.md").as_posix()
            return [Paragraph(f"No `tables.json` in this folder (written by an older waiter); "
                              f"its tables are in [{md}]({md}).")]
        return [Paragraph("No tables in this folder (neither `tables.json` nor `table.md`).")]
    out: list[Block] = []
    for b in from_dict(c.tables):
        if isinstance(b, Heading):
            if b.level <= 1:
                continue
            b = Heading(b.text, b.level + 1)
        out.append(b)
    return out


def _duration(s) -> str:
    if not isinstance(s, (int, float)):
        return MISSING
    return f"{s:.1f} s" if s < 120 else f"{s / 60:.1f} min" if s < 7200 else f"{s / 3600:.1f} h"


def _trials(n) -> str:
    return f"{n} trial{'' if n == 1 else 's'}"


def provenance_table(c: Campaign) -> Table:
    """The run's provenance (provenance.json; what campaign.yaml tells for older folders)."""
    p = c.provenance or {}
    seeds = p.get("trial_seeds") or []
    rows = [["waiter", p.get("waiter_version") or c.resolved.get("waiter_version") or MISSING],
            ["git commit", p.get("git_commit") or MISSING],
            *[[name, v or MISSING] for name, v in (p.get("packages") or {}).items()],
            ["Python", p.get("python") or MISSING],
            ["machine", f"{p['platform']}, {p.get('cpu_count')} CPUs" if p.get("platform") else MISSING],
            ["date", p.get("date") or MISSING],
            ["seed", f"{c.campaign.get('seed')} (trial i draws from SeedSequence([seed, i, stream]))"],
            ["trial seeds", ", ".join(map(str, seeds)) or MISSING],
            ["wall time", f"{_duration(p.get('wall_s_trials'))} summed over {_trials(p.get('trials'))}; "
                          f"{_duration(p.get('elapsed_s'))} elapsed in the last run" if p else MISSING]]
    notes = [] if c.provenance else ["No `provenance.json` in this folder (written by an older waiter)."]
    return Table(["provenance", ""], rows, "Provenance:", align=["l", "l"], notes=notes, fold=True)


def _partial(c: Campaign) -> str:
    """"; **partial (k of n trials)**, ..." for a run short of its campaign's full count, else ""."""
    if not c.partial:
        return ""
    confs = ", ".join(f"{name} {n}" for name, n in c.configurations.items())
    held = f": the campaign's configurations hold {confs}" if confs else ""
    ran = f"; ran {', '.join(c.configurations_run)}" if c.configurations_run else ""
    return f"; **{c.partial}**{held}{ran}"


def plot_blocks(c: Campaign) -> list[Block]:
    """The folder's plots, each with its sentence; a kind's failure breakdown only when a trial
    did not pass (a sentence instead)."""
    from waiter_cli.report.captions import FAILURE_PLOTS, NO_FAILURES, caption

    s = c.summary or {}
    failures = FAILURE_PLOTS.get(c.kind)
    none_failed = failures is not None and not s.get("fail") and not s.get("error")
    out: list[Block] = []
    for png in sorted((c.path / "plots").glob("*.png")):
        if none_failed and png.name == failures:
            continue  # a stale file from an earlier run
        out.append(Image(f"{c.rel.as_posix()}/plots/{png.name}", png.stem, caption(c.kind, png.name)))
    return out + ([Paragraph(NO_FAILURES)] if none_failed else [])


def campaign_section(c: Campaign, level: int = 2, render: Render | None = None) -> list[Block]:
    """One campaign: heading, what ran, counts, tables, failures, plots, clips and provenance."""
    rel = c.rel.as_posix()
    scenario = (c.resolved.get("scenario") or {}).get("name", MISSING)
    csv = f"[{rel}/trials.csv]({rel}/trials.csv)" if (c.path / "trials.csv").exists() else "no trials.csv"
    doc: list[Block] = [
        Heading(c.name, level),
        Paragraph(f"kind `{c.kind}`, profile `{c.profile}`, scenario `{scenario}`, seed {c.campaign.get('seed')}, "
                  f"waiter {c.resolved.get('waiter_version', '?')}; every trial: {csv}")]
    s = c.summary
    if s is None:
        return doc + [Paragraph("No `summary.json`: the run has not finished (run the campaign again to resume it)."),
                      provenance_table(c)]
    tables = campaign_tables(c)
    doc += [Paragraph(f"**{s['pass']} pass, {s['fail']} fail, {s['error']} error** "
                      f"of {s['finished']} finished trials ({s['trials']} planned){_partial(c)}"), *tables]
    listed = any(isinstance(b, Paragraph) and b.text == "Failed trials:" for b in tables)
    if s.get("failures") and not listed:  # the kind's own list of failed trials is enough
        doc += [Paragraph("Failures:"), Bullets([f"{k} ({v})" for k, v in s["failures"].items()])]
    doc += plot_blocks(c) + clip_blocks(c, render)
    return doc + [provenance_table(c)]


def report_document(root: Path, campaigns: list[Campaign], render: Render | None = None) -> list[Block]:
    """The whole report; draws ``root/report_overview.png``; ``render`` makes missing clips."""
    from waiter_cli.report.overview import THESIS_TABLES, ordered, overview
    from waiter_cli.report.overview_plot import CAPTION, FILE, overview_figure
    from waiter_cli.report.sweeps import find_sweeps, sweep_blocks

    date = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    sweeps, campaigns = find_sweeps(Path(root), campaigns)  # variants are compared among themselves only
    n = len(campaigns) + sum(len(s.variants) for s in sweeps)
    in_sweeps = f" ({n - len(campaigns)} of them variants of {len(sweeps)} sweep{'s' if len(sweeps) != 1 else ''})" \
        if sweeps else ""
    doc: list[Block] = [Heading("waiter report", 1),
                        Paragraph(f"{n} campaign folder{'s' if n != 1 else ''}{in_sweeps} under "
                                  f"`{Path(root).resolve()}`, reported {date}."),
                        overview(campaigns)]
    if overview_figure(campaigns, Path(root) / FILE) is not None:
        doc.append(Image(FILE, "overview: pass rates", CAPTION))
    placed: set[int] = set()
    for spec in THESIS_TABLES:
        doc.append(Heading(spec.label, 1))
        mine = ordered(spec, campaigns)
        if not mine:
            doc.append(Paragraph(f"Not run: no campaign of kind `{spec.kind}` under this folder."))
        for c in mine:
            placed.add(id(c))
            doc += campaign_section(c, render=render)
    others = [c for c in campaigns if id(c) not in placed]
    if others:
        doc.append(Heading("Other campaigns", 1))
        for c in others:
            doc += campaign_section(c, render=render)
    if sweeps:
        doc.append(Heading("Sweeps", 1))
        for s in sweeps:
            doc += [Heading(f"Sweep {s.name}", 2), *sweep_blocks(s)]
            for _, c in s.variants:
                doc += campaign_section(c, level=3, render=render)
    return doc


def write_report(root: Path, render: Render | None = None, campaigns: list[Campaign] | None = None) -> Path:
    """Write ``root/report.md`` and ``root/report.html``; returns the Markdown's path. ``render(folder,
    trial, out)`` writes a missing clip (without it, only the clips already cached are shown);
    ``campaigns`` are ``find_campaigns(root)`` when the caller has them already."""
    root = Path(root)
    if not root.is_dir():
        raise UserError(f"{root}: no such folder")
    if campaigns is None:
        campaigns = find_campaigns(root)
    if not campaigns:
        raise UserError(f"{root}: no campaign results found (folders with a campaign.yaml)")
    doc = report_document(root, campaigns, render)
    from waiter_cli.report.render import to_html, to_markdown

    out = root / "report.md"
    out.write_text(to_markdown(doc))
    (root / "report.html").write_text(to_html(doc, f"waiter report: {root.resolve().name}", base=root))
    return out
