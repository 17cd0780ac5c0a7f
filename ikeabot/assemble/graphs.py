"""The plan's partial order as an inline SVG for the report.

One box per step, in layers by the longest chain of steps before
it (a step sits below everything it waits for); edges are the transitive
reduction of the order (an edge implied by two others is not drawn); within
a layer, boxes are sorted by the mean position of their predecessors, which
keeps most edges uncrossed. A step's colour is its action's.
"""
from __future__ import annotations

import html

import networkx as nx

PALETTE = ("#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2", "#edc948", "#b07aa1", "#ff9da7",
           "#9c755f", "#bab0ac")
FONT = "font-family='ui-monospace, SFMono-Regular, Menlo, Consolas, monospace'"
CHAR_W = 6.6  # px per character at 11 px monospace


def action_colours(actions) -> dict[str, str]:
    return {a: PALETTE[i % len(PALETTE)] for i, a in enumerate(sorted(set(actions)))}


def _split(text: str) -> tuple[str, str]:
    """`attach_leg(robot[0], leg[1])` → (`attach_leg`, `(robot[0], leg[1])`)."""
    name, paren, rest = text.partition("(")
    return name, (paren + rest) if paren else ""


def layers(order: nx.DiGraph) -> dict[int, int]:
    depth = {}
    for n in nx.topological_sort(order):
        depth[n] = max((depth[p] + 1 for p in order.predecessors(n)), default=0)
    return depth


def plan_svg(steps: list[str], edges: list[tuple[int, int]]) -> str:
    """`steps` are the step texts in plan order, `edges` 1-based (before, after) pairs."""
    g = nx.DiGraph()
    g.add_nodes_from(range(1, len(steps) + 1))
    g.add_edges_from(edges)
    if not nx.is_directed_acyclic_graph(g):
        raise ValueError("the plan's order has a cycle")
    red = nx.transitive_reduction(g)
    depth = layers(g)
    rows: dict[int, list[int]] = {}
    for n in sorted(g.nodes):
        rows.setdefault(depth[n], []).append(n)
    colours = action_colours(_split(s)[0] for s in steps)
    label_len = max((max(len(_split(s)[0]) + 4, len(_split(s)[1])) for s in steps), default=10)
    box_w, box_h, gap_x, gap_y, pad = label_len * CHAR_W + 16, 36, 24, 34, 12
    width_n = max((len(r) for r in rows.values()), default=1)
    total_w = pad * 2 + width_n * box_w + (width_n - 1) * gap_x
    pos: dict[int, tuple[float, float]] = {}
    for d in sorted(rows):
        row = rows[d]
        if d > 0:
            row.sort(key=lambda n: (sum(pos[p][0] for p in g.predecessors(n)) / max(1, g.in_degree(n)), n))
        x0 = (total_w - (len(row) * box_w + (len(row) - 1) * gap_x)) / 2
        for k, n in enumerate(row):
            pos[n] = (x0 + k * (box_w + gap_x), pad + d * (box_h + gap_y))
    total_h = pad * 2 + len(rows) * box_h + (len(rows) - 1) * gap_y
    out = [f"<svg xmlns='http://www.w3.org/2000/svg' class='plan-graph' width='{total_w:.0f}' height='{total_h:.0f}' "
           f"viewBox='0 0 {total_w:.0f} {total_h:.0f}' role='img' aria-label='partial order of the plan'>",
           "<defs><marker id='arrow' viewBox='0 0 10 10' refX='10' refY='5' markerWidth='7' markerHeight='7' "
           "orient='auto-start-reverse'><path d='M0,0 L10,5 L0,10 z' fill='#667'/></marker></defs>"]
    for a, b in sorted(red.edges):
        (xa, ya), (xb, yb) = pos[a], pos[b]
        x1, y1, x2, y2 = xa + box_w / 2, ya + box_h, xb + box_w / 2, yb
        mid = (y1 + y2) / 2
        out.append(f"<path d='M{x1:.1f},{y1:.1f} C{x1:.1f},{mid:.1f} {x2:.1f},{mid:.1f} {x2:.1f},{y2:.1f}' "
                   f"fill='none' stroke='#889' stroke-width='1.3' marker-end='url(#arrow)'/>")
    for n in sorted(g.nodes):
        x, y = pos[n]
        name, args = _split(steps[n - 1])
        c = colours[name]
        out.append(f"<g class='step'><title>s{n}: {html.escape(steps[n - 1])}</title>"
                   f"<rect x='{x:.1f}' y='{y:.1f}' width='{box_w:.1f}' height='{box_h}' rx='6' fill='{c}' "
                   f"fill-opacity='0.16' stroke='{c}' stroke-width='1.5'/>"
                   f"<text x='{x + 8:.1f}' y='{y + 15:.1f}' font-size='11' {FONT} fill='#223'>"
                   f"<tspan font-weight='bold'>s{n}</tspan> {html.escape(name)}</text>"
                   f"<text x='{x + 8:.1f}' y='{y + 29:.1f}' font-size='10' {FONT} fill='#556'>{html.escape(args)}</text>"
                   f"</g>")
    out.append("</svg>")
    return "".join(out)
