"""The plan as plain dicts for sos_msgs/SearchPlan + PlanNode, and as a Graphviz drawing.

The drawing follows the papers' figures (000 Fig. 5-6, 001 Fig. 4): decision nodes are boxes,
chance nodes circles, reward leaves plain text; control edges carry their length, result edges
their probability (green success, red failure); the all-success path is blue, the alternatives
not taken at the root are dashed with an upper bound of their utility.
"""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from .model import PlanInputError

_MSG_NODE_FIELDS = ("id", "type", "viewpoint_id", "object_ids", "utility", "probability",
                    "control_length_m", "children", "outcome_labels")


def plan_to_msg_dict(plan) -> dict:
    """Fields of sos_msgs/SearchPlan (no header); nodes as PlanNode dicts."""
    nodes = []
    for n in plan.nodes:
        d = {k: getattr(n, k) for k in _MSG_NODE_FIELDS}
        d["object_ids"] = [int(x) for x in n.object_ids]
        d["children"] = [int(x) for x in n.children]
        d["outcome_labels"] = list(n.outcome_labels)
        d["viewpoint_id"] = int(n.viewpoint_id)
        d["control_length_m"] = float(n.control_length_m)
        nodes.append(d)
    bound = plan.utility_bound
    return {
        "expected_utility": float(plan.expected_utility),
        "optimal": bool(plan.optimal),
        "utility_bound": float(bound) if bound == bound else 0.0,
        "chosen_viewpoints": [int(v) for v in plan.chosen_viewpoints],
        "root": int(plan.root),
        "nodes": nodes,
        "planning_ms": float(plan.planning_ms),
    }


def _esc(s: str) -> str:
    return s.replace("\\", "\\\\").replace('"', '\\"')


def plan_to_dot(plan, title: str | None = None, max_alternatives: int = 4,
                max_nodes: int = 400) -> str:
    """Graphviz source of the plan's decision graph."""
    from .planner import CHANCE, DECISION

    best_path: set[int] = set()
    node = plan.root
    chosen = plan.chosen_viewpoints
    # mark the all-success path
    i = 0
    while node >= 0 and i <= len(chosen):
        best_path.add(node)
        c = plan.next_chance(node)
        if c is None:
            break
        best_path.add(c)
        n = plan.nodes[c]
        nxt = -1
        best = None
        for child, o in zip(n.children, n.outcomes):
            key = (sum(q is not None for q in o.values()), plan.nodes[child].probability)
            if key[0] > 0 and (best is None or key > best):
                best, nxt = key, child
        node = nxt
        i += 1
    lines = ["digraph plan {", '  rankdir=LR; node [fontname="Helvetica", fontsize=10];',
             '  edge [fontname="Helvetica", fontsize=9];']
    head = title or "decision-analysis graph"
    tag = "optimal" if plan.optimal else f"anytime, optimum <= {plan.utility_bound:.4f}"
    lines.append(f'  labelloc=t; label="{_esc(head)}\\nU = {plan.expected_utility:.4f} ({tag})";')
    if plan.status != "plan":
        lines.append(f'  x [shape=box, label="{_esc(plan.status)}: {_esc(plan.reason)}"];')
        lines.append("}")
        return "\n".join(lines) + "\n"
    shown = plan.nodes[:max_nodes]
    for n in shown:
        blue = ', color="blue", penwidth=2' if n.id in best_path else ""
        if n.type == DECISION:
            lab = "Start" if n.id == plan.root else f"D{n.id}"
            lines.append(f'  n{n.id} [shape=box, label="{lab}\\nU={n.utility:.4f}"{blue}];')
        elif n.type == CHANCE:
            objs = ",".join(str(o) for o in n.object_ids)
            lines.append(f'  n{n.id} [shape=circle, label="V{n.viewpoint_id}\\no{objs}\\n'
                         f'Ps={n.probability:.2f}\\nU={n.utility:.4f}"{blue}];')
        else:
            found = ",".join(n.found) or "-"
            lines.append(f'  n{n.id} [shape=plaintext, label="R={n.utility:.4f}\\n'
                         f'found {found}\\n{n.length_m:.1f} m"];')
    for n in shown:
        if n.type == DECISION:
            for c in n.children:
                if c < max_nodes:
                    blue = ', color="blue", penwidth=2' if c in best_path else ""
                    lines.append(f'  n{n.id} -> n{c} [label="d={plan.nodes[c].control_length_m:.2f} m"{blue}];')
        elif n.type == CHANCE:
            for c, lab, o in zip(n.children, n.outcome_labels, n.outcomes):
                if c >= max_nodes:
                    continue
                ok = any(q is not None for q in o.values())
                col = "blue" if c in best_path else ("darkgreen" if ok else "red")
                lines.append(f'  n{n.id} -> n{c} [label="{_esc(lab)}\\np={plan.nodes[c].probability:.2f}", '
                             f'color="{col}", fontcolor="{col}"];')
    if len(plan.nodes) > max_nodes:
        lines.append(f'  more [shape=note, label="{len(plan.nodes) - max_nodes} more nodes not drawn"];')
    # alternatives at the root that the plan does not take
    first = plan.first_viewpoint
    k = 0
    for vid, d, ub in plan.alternatives:
        if vid == first or k >= max_alternatives:
            continue
        k += 1
        lines.append(f'  alt{vid} [shape=circle, style=dashed, color=gray, fontcolor=gray, '
                     f'label="V{vid}\\nU<={ub:.4f}"];')
        lines.append(f'  n{plan.root} -> alt{vid} [style=dashed, color=gray, fontcolor=gray, '
                     f'label="d={d:.2f} m"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_dot(plan, path: str, png: bool = True, **kw) -> list[str]:
    """Write ``path`` (.dot) and, if Graphviz ``dot`` is installed, the PNG next to it."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(plan_to_dot(plan, **kw))
    out = [str(p)]
    if png:
        exe = shutil.which("dot")
        if exe is None:
            raise PlanInputError("Graphviz 'dot' is not installed (Debian package graphviz)")
        png_path = p.with_suffix(".png")
        r = subprocess.run([exe, "-Tpng", str(p), "-o", str(png_path)], capture_output=True,
                           text=True, timeout=60)
        if r.returncode != 0:
            raise PlanInputError(f"dot failed on {p}: {r.stderr.strip()[:300]}")
        out.append(str(png_path))
    return out
