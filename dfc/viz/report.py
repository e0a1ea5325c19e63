"""``dfc view``: one self-contained HTML file for a recording.

The page holds, inline and with no external resource: the run's metadata, the architecture diagram
(the recorded YAML drawn again, as SVG: the module overview, ``dfc.viz.overview``, and one overview per
module, shown one at a time: clicking a module's box opens it, the path above the diagram goes back up),
one panel per probe with its plot (a PNG data URI), and the world events (a timeline and a table).
Clicking an element of the diagram selects it: its probe panels are highlighted and scrolled to;
clicking a panel's title opens the diagram its element is drawn in and shows it there.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from typing import Any, Optional

from dfc.lang.diagnostics import DiagnosticError
from dfc.viz import diagram as diagrams
from dfc.viz.inspect import describe_run
from dfc.viz.overview import module_paths, overview
from dfc.viz.plots import RunFigure, events_timeline, plot_probes
from dfc.runtime.events import CORE_COLUMNS
from dfc.viz.run import Run, events_as_rows
from dfc.viz.vocabulary import describe, dims

EVENT_ROWS = 2000
DPI = 80


def build_report(run: Run) -> str:
    """The HTML text of the report."""
    drawing, elements, problem = _diagram(run)
    probes = sorted(run.probes)
    panels = "\n".join(_panel(run, name, elements) for name in probes)
    title = f"{run.name} · {run.path.name}"
    return _PAGE.format(
        title=_esc(title),
        meta=_esc("\n".join(describe_run(run))),
        diagram=drawing or f'<p class="problem">the architecture could not be drawn: {_esc(problem)}</p>',
        legend=_svg(diagrams.svg_text(diagrams.legend())),
        elements=json.dumps(elements).replace("</", "<\\/"),
        count=len(probes),
        panels=panels or "<p>this recording holds no probes</p>",
        events=_events(run),
        style=_STYLE,
        script=_SCRIPT,
    )


def _diagram(run: Run) -> tuple[str, dict[str, Any], str]:
    """Inline SVG of the recorded architecture, element facts for the page script, or the problem."""
    probed: dict[str, list[str]] = {}
    for name in run.probes:
        probed.setdefault(run.element_of(name), []).append(name)
    try:
        network = run.network()
    except DiagnosticError as exc:
        return "", {}, "; ".join(d.message for d in exc.diagnostics.sorted())
    except (ValueError, OSError) as exc:
        return "", {}, str(exc)
    elements = {}
    for path, element in network.architecture.elements.items():
        shape = tuple(network.nodes[path].shape)
        elements[path] = {"kind": element.kind, "what": describe(element, shape), "module": element.module, "description": element.spec.description, "probes": probed.get(path, [])}
    views = []
    for path in ["", *module_paths(network)]:
        svg = _svg(diagrams.svg_text(overview(network, path, probed=probed)))
        hidden = " hidden" if path else ""
        views.append(f'<div class="view" data-module="{_esc(path)}"{hidden}>{svg}</div>')
    return "".join(views), elements, ""


def _svg(text: str) -> str:
    """An SVG document as an inline fragment: no XML declaration, doctype or comments before ``<svg``."""
    return text[text.index("<svg"):]


def _png(figure: RunFigure) -> str:
    buffer = io.BytesIO()
    figure.figure.savefig(buffer, format="png", dpi=DPI)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def _panel(run: Run, name: str, elements: dict[str, Any]) -> str:
    element = run.element_of(name)
    stats = ""
    if len(run.probes[name]) < 2 and run.steps:  # 2-D probes can be large: only their snapshots are read
        values = run.values(name)
        stats = f" · min {float(values.min()):.4g} · max {float(values.max()):.4g}"
    kind = elements.get(element, {}).get("kind", "")
    what = f"{kind} · {dims(run.probes[name])}" if kind else dims(run.probes[name])
    image = _png(plot_probes(run, [name], width=11.0)) if run.steps else ""
    body = f'<img alt="{_esc(name)}" src="{image}">' if image else "<p>no steps recorded</p>"
    return (
        f'<section class="panel" id="panel-{_esc(name)}" data-element="{_esc(element)}" data-probe="{_esc(name)}">'
        f'<h3 title="show in the diagram">{_esc(name)} <small>{_esc(what)}{stats}</small></h3>{body}</section>'
    )


def _events(run: Run) -> str:
    rows = events_as_rows(run)
    if not rows:
        return "<p>no world events recorded</p>"
    timeline = events_timeline(run, width=11.0)
    fields = [name for name in rows[0] if name not in CORE_COLUMNS]  # the world's own, as the recording stored them
    units = {f.name: f.unit for f in run.event_schema.fields}
    titles = [name.replace("_", " ") + (f" ({units[name]})" if units.get(name) else "") for name in fields]
    head = "".join(f"<th>{_esc(h)}</th>" for h in ("time (s)", "kind", "object", *titles, "value", "detail"))
    body = []
    for r in rows[:EVENT_ROWS]:
        cells = (f"{r['time_ms'] / 1000:.3f}", r["kind"], r["object"], *(_num(r[name]) for name in fields), _num(r["value"]), r["detail"])
        body.append(f'<tr class="event kind-{_esc(r["kind"])}">' + "".join(f"<td>{_esc(c)}</td>" for c in cells) + "</tr>")
    more = f"<p>{len(rows) - EVENT_ROWS} more events not listed</p>" if len(rows) > EVENT_ROWS else ""
    image = f'<img alt="world events" src="{_png(timeline)}">' if timeline else ""
    return f'{image}<table id="events-table"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>{more}'


def _num(value: float) -> str:
    return "" if math.isnan(value) else f"{value:.4g}"


def _esc(text: Optional[str]) -> str:
    return html.escape(str(text or ""), quote=True)


_STYLE = """
body { font: 14px/1.4 Helvetica, Arial, sans-serif; margin: 0; color: #1b1b1b; background: #fafafa; }
header, main { padding: 0 1.5rem; }
h1 { font-size: 1.4rem; margin: 1rem 0 .3rem; }
h2 { font-size: 1.1rem; margin: 1.4rem 0 .4rem; border-bottom: 1px solid #ddd; }
pre.meta { background: #fff; border: 1px solid #ddd; padding: .6rem; overflow-x: auto; font-size: 12px; }
#diagram { background: #fff; border: 1px solid #ddd; overflow: auto; max-height: 75vh; }
#diagram.fit svg { width: 100%; height: auto; }
#selection { position: sticky; top: 0; background: #fff8e5; border: 1px solid #f0d9a0; padding: .35rem .6rem; min-height: 1.2em; z-index: 2; }
#legend-box svg { max-width: 100%; height: auto; }
g.node.probed { cursor: pointer; }
g.node.module.box { cursor: zoom-in; }
#crumbs { margin: .3rem 0; }
#crumbs a { color: #1f5fa8; cursor: pointer; text-decoration: underline; }
g.node.element { cursor: pointer; }
g.node.selected polygon, g.node.selected path, g.node.selected ellipse { stroke: #e67e22; stroke-width: 4; }
.panel { background: #fff; border: 1px solid #ddd; margin: .6rem 0; padding: .4rem .6rem; scroll-margin-top: 3rem; }
.panel h3 { font-size: 1rem; margin: .2rem 0; cursor: pointer; }
.panel h3 small { font-weight: normal; color: #666; }
.panel img { max-width: 100%; }
.panel.highlight { outline: 3px solid #e67e22; background: #fff8e5; }
table { border-collapse: collapse; background: #fff; font-size: 12px; }
td, th { border: 1px solid #ddd; padding: 2px 6px; text-align: left; }
.problem { color: #b03a2e; }
button { font: inherit; }
"""

_SCRIPT = """
(function () {
  const elements = JSON.parse(document.getElementById('element-data').textContent);
  const selection = document.getElementById('selection');
  const panels = Array.from(document.querySelectorAll('.panel'));
  function select(path, scroll) {
    document.querySelectorAll('.selected').forEach(function (n) { n.classList.remove('selected'); });
    panels.forEach(function (p) { p.classList.remove('highlight'); });
    const node = document.getElementById('el-' + path);
    if (node) { node.classList.add('selected'); }
    const mine = panels.filter(function (p) { return p.dataset.element === path; });
    mine.forEach(function (p) { p.classList.add('highlight'); });
    const info = elements[path] || {};
    let text = path + ' · ' + (info.kind || '') + ' · ' + (info.what || '');
    if (info.description) { text += ' — ' + info.description; }
    text += mine.length ? ' · recorded: ' + mine.map(function (p) { return p.dataset.probe; }).join(', ') : ' · not recorded';
    selection.textContent = text;
    if (scroll === 'panel' && mine.length) { mine[0].scrollIntoView({block: 'start'}); }
    if (scroll === 'node' && node) { node.scrollIntoView({block: 'center', inline: 'center'}); }
  }
  const views = Array.from(document.querySelectorAll('#diagram .view'));
  const crumbs = document.getElementById('crumbs');
  function open(module) {
    views.forEach(function (v) { v.hidden = v.dataset.module !== module; });
    crumbs.textContent = '';
    const parts = module ? module.split('.') : [];
    for (let i = 0; i <= parts.length; i++) {
      const path = parts.slice(0, i).join('.');
      const link = document.createElement(i < parts.length ? 'a' : 'b');
      link.textContent = i ? parts[i - 1] : 'architecture';
      link.dataset.module = path;
      if (i < parts.length) { link.addEventListener('click', function () { open(path); }); }
      if (i) { crumbs.appendChild(document.createTextNode(' › ')); }
      crumbs.appendChild(link);
    }
    crumbs.dataset.module = module;
  }
  document.querySelectorAll('#diagram g.node.module.box').forEach(function (g) {
    g.addEventListener('click', function (event) { event.preventDefault(); open(g.id.slice(4)); });
  });
  open('');
  document.querySelectorAll('#diagram g.node.element').forEach(function (g) {
    g.addEventListener('click', function (event) { event.preventDefault(); select(g.id.slice(3), 'panel'); });
  });
  panels.forEach(function (p) {
    p.querySelector('h3').addEventListener('click', function () {
      const info = elements[p.dataset.element];
      if (info) { open(info.module); }
      select(p.dataset.element, 'node');
    });
  });
  const box = document.getElementById('diagram');
  document.getElementById('fit').addEventListener('click', function () { box.classList.toggle('fit'); });
})();
"""

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>{style}</style>
</head>
<body>
<header>
<h1>{title}</h1>
<pre class="meta">{meta}</pre>
</header>
<main>
<h2>Architecture <button id="fit" type="button">fit / actual size</button></h2>
<div id="selection">click an element of the diagram: its recorded activity is highlighted below; click a module's box to open it</div>
<nav id="crumbs"></nav>
<div id="diagram" class="fit">{diagram}</div>
<details id="legend-box"><summary>legend</summary>{legend}</details>
<h2>Probes ({count})</h2>
<div id="panels">{panels}</div>
<h2>World events</h2>
<div id="events">{events}</div>
</main>
<script type="application/json" id="element-data">{elements}</script>
<script>{script}</script>
</body>
</html>
"""
