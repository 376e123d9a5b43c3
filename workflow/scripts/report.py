#!/usr/bin/env python3
"""The reproduction report: one offline HTML page and its Markdown twin over every study run.

    report.py --root out/reproduce --out out/reproduce/report [--pending "study ..."]

Collects ROOT/<study>/tables/<paper>.md (written by paper_tables.py, named by its paper.json), the pictures the studies
rendered (ROOT/<study>/pictures/*.png), their 3D viewer pages (ROOT/<study>/viewer/*/index.html)
and every run.json under ROOT/<study>/, and writes OUT/index.html (self-contained apart from
the linked files; relative links, opens from file:// with no server) and OUT/report.md.
"""
import argparse
import html
import json
import os
import re
import sys


def md_inline(text):
    """The inline Markdown paper_tables.py writes: `code`, **bold**, [text](link)."""
    out = html.escape(text)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", out)
    out = re.sub(r"\[([^\]]+)\]\(([^)]+)\)", r'<a href="\2">\1</a>', out)
    return out


def md_to_html(markdown, link_prefix):
    """Headings, bullets, pipe tables and paragraphs (the subset paper_tables.py writes).
    Relative links are rewritten to start at link_prefix (the tables folder, seen from the report)."""
    markdown = re.sub(r"\]\((?!https?:|/)([^)]+)\)", lambda m: f"]({link_prefix}/{m.group(1)})", markdown)
    lines, out, i = markdown.splitlines(), [], 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                cells = [c.strip() for c in lines[i].strip().strip("|").split("|")]
                if not all(re.fullmatch(r":?-+:?", c) for c in cells):
                    rows.append(cells)
                i += 1
            out.append("<table>")
            out.append("<tr>" + "".join(f"<th>{md_inline(c)}</th>" for c in rows[0]) + "</tr>")
            for r in rows[1:]:
                out.append("<tr>" + "".join(f"<td>{md_inline(c)}</td>" for c in r) + "</tr>")
            out.append("</table>")
            continue
        if line.startswith("#"):
            level = min(len(line) - len(line.lstrip("#")) + 1, 6)
            out.append(f"<h{level}>{md_inline(line.lstrip('#').strip())}</h{level}>")
        elif line.startswith("- "):
            out.append("<ul>")
            while i < len(lines) and lines[i].startswith("- "):
                out.append(f"<li>{md_inline(lines[i][2:])}</li>")
                i += 1
            out.append("</ul>")
            continue
        elif line.strip():
            out.append(f"<p>{md_inline(line)}</p>")
        i += 1
    return "\n".join(out)


def find_studies(root):
    """(study folder name, its paper page) for every ROOT/<study>/tables/paper.json."""
    studies = []
    for name in sorted(os.listdir(root)) if os.path.isdir(root) else []:
        index = os.path.join(root, name, "tables", "paper.json")
        if os.path.exists(index):
            with open(index) as f:
                page = json.load(f)["page"]
            studies.append((name, os.path.join(root, name, "tables", page)))
    return studies


def files_under(folder, suffix):
    found = []
    for dirpath, _, names in os.walk(folder):
        found += [os.path.join(dirpath, n) for n in names if n.endswith(suffix)]
    return sorted(found)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--pending", default="")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rel = lambda p: os.path.relpath(p, args.out)
    studies = find_studies(args.root)
    if not studies:
        print(f"report: no study tables under {args.root}", file=sys.stderr)
        return 2
    body, md = [], ["# semslam: the seed papers' tables, reproduced", ""]
    for name, paper_md in studies:
        with open(paper_md) as f:
            text = f.read()
        tables_dir = os.path.dirname(paper_md)
        body.append(f'<section id="{html.escape(name)}">')
        body.append(md_to_html(text, rel(tables_dir)))
        md.append(re.sub(r"\]\((?!https?:|/)([^)]+)\)", lambda m: f"]({rel(tables_dir)}/{m.group(1)})", text))
        study_dir = os.path.join(args.root, name)
        pictures = files_under(os.path.join(study_dir, "pictures"), ".png")
        if pictures:
            body.append("<h3>Pictures</h3><div class=\"pictures\">")
            md.append("### Pictures\n")
            for p in pictures:
                caption = os.path.splitext(os.path.basename(p))[0].replace("_", " ")
                body.append(f'<figure><img src="{html.escape(rel(p))}" alt="{html.escape(caption)}">'
                            f"<figcaption>{html.escape(caption)}</figcaption></figure>")
                md.append(f"![{caption}]({rel(p)})")
            body.append("</div>")
            md.append("")
        viewers = files_under(os.path.join(study_dir, "viewer"), "index.html")
        if viewers:
            body.append("<h3>3D viewer</h3><ul>")
            md.append("### 3D viewer\n")
            for v in viewers:
                label = os.path.basename(os.path.dirname(v))
                body.append(f'<li><a href="{html.escape(rel(v))}">{html.escape(label)}</a></li>')
                md.append(f"- [{label}]({rel(v)})")
            body.append("</ul>")
            md.append("")
        runs = files_under(study_dir, "run.json")
        body.append(f"<details><summary>{len(runs)} run records (run.json)</summary><ul>")
        body += [f'<li><a href="{html.escape(rel(r))}">{html.escape(os.path.relpath(r, study_dir))}</a></li>' for r in runs]
        body.append("</ul></details></section>")
        md.append(f"{len(runs)} run records: " + ", ".join(f"[{os.path.relpath(r, study_dir)}]({rel(r)})" for r in runs[:50]))
        md.append("")
    if args.pending.strip():
        note = "Not reproduced yet (their tools are open issues): " + ", ".join(args.pending.split())
        body.append(f"<p><i>{html.escape(note)}</i></p>")
        md.append(f"*{note}*")
    page = ("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>semslam reproduction report</title>\n"
            "<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}"
            "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}"
            "th{background:#eee}td:first-child,th:first-child{text-align:left}code{background:#f4f4f4}"
            ".pictures{display:flex;flex-wrap:wrap;gap:1em}figure{margin:0}img{max-width:560px;border:1px solid #ccc}"
            "</style>\n"
            # On load the page records how many of its images decoded (data-images-loaded="k/n"
            # on <body>, and the status line): the headless check reads it from the DOM.
            "<script>window.addEventListener('load',function(){var im=document.images,ok=0;"
            "for(var i=0;i<im.length;i++)if(im[i].complete&&im[i].naturalWidth>0)ok++;"
            "document.body.setAttribute('data-images-loaded',ok+'/'+im.length);"
            "document.getElementById('status').textContent='images loaded: '+ok+' of '+im.length;});</script>\n"
            "</head><body>\n<h1>semslam: the seed papers' tables, reproduced</h1>\n<p id=\"status\"></p>\n"
            + "\n".join(body) + "\n</body></html>\n")
    with open(os.path.join(args.out, "index.html"), "w") as f:
        f.write(page)
    with open(os.path.join(args.out, "report.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print(f"report: {len(studies)} studies -> {args.out}/index.html")
    return 0


if __name__ == "__main__":
    sys.exit(main())
