"""The report page: sections of text, tables and figures, written as HTML or Markdown."""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd


@dataclass
class Section:
    title: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[tuple[str, pd.DataFrame]] = field(default_factory=list)   # (caption, table)
    figures: list[tuple[Path, str]] = field(default_factory=list)          # (png, caption)


CSS = """body{font-family:system-ui,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;
color:#222}h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:2em}
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0 1em}td,th{border:1px solid #ccc;
padding:2px 6px;text-align:right}th{background:#f3f3f3}figure{margin:1em 0}img{max-width:100%;
border:1px solid #ddd}figcaption{font-size:0.85em;color:#555}p.caption{font-size:0.85em;
color:#555;margin-bottom:0}"""


def _cell(value) -> str:
    if value is None or (isinstance(value, float) and value != value):
        return "–"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def write_html(path: Path, title: str, sections: list[Section]) -> Path:
    """One self-contained HTML page; figures are linked relative to the page."""
    out = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
           f"</title><style>{CSS}</style></head><body><h1>{html.escape(title)}</h1>"]
    for s in sections:
        out.append(f"<h2>{html.escape(s.title)}</h2>")
        out += [f"<p>{html.escape(p)}</p>" for p in s.paragraphs]
        for caption, table in s.tables:
            if caption:
                out.append(f"<p class='caption'>{html.escape(caption)}</p>")
            head = "".join(f"<th>{html.escape(str(c))}</th>" for c in table.columns)
            rows = "".join("<tr>" + "".join(f"<td>{html.escape(_cell(v))}</td>" for v in row)
                           + "</tr>" for row in table.itertuples(index=False))
            out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        for png, caption in s.figures:
            rel = html.escape(png.name)
            out.append(f"<figure><a href='{rel}'><img src='{rel}' alt='{html.escape(caption)}'>"
                       f"</a><figcaption>{html.escape(caption)}</figcaption></figure>")
    out.append("</body></html>")
    path.write_text("\n".join(out), encoding="utf-8")
    return path


def write_markdown(path: Path, title: str, sections: list[Section]) -> Path:
    """The same page as Markdown (GitHub flavour: pipe tables, relative image links)."""
    out = [f"# {title}", ""]
    for s in sections:
        out += [f"## {s.title}", ""]
        for p in s.paragraphs:
            out += [p, ""]
        for caption, table in s.tables:
            if caption:
                out += [f"*{caption}*", ""]
            out.append("| " + " | ".join(str(c) for c in table.columns) + " |")
            out.append("|" + "---|" * len(table.columns))
            for row in table.itertuples(index=False):
                out.append("| " + " | ".join(_cell(v).replace("|", "\\|") for v in row) + " |")
            out.append("")
        for png, caption in s.figures:
            out += [f"![{caption}]({png.name})", "", f"*{caption}*", ""]
    path.write_text("\n".join(out), encoding="utf-8")
    return path
