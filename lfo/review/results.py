"""Results of the rating sessions: one computation behind the page, the JSON and the CSV.

``results(store)`` is the single source; ``/results`` renders it, ``/api/results`` returns it,
``/results/grades.csv`` and ``/results/answers.csv`` export it, and ``/results/confusion.png``
draws its which-sentence confusion matrix. All of them are the experimenter's: they need the
token the server printed (``Authorization: Bearer`` or the cookie ``POST /experimenter`` sets).
CSV cells that a spreadsheet would run as a formula are neutralised (:func:`csv_cell`).
"""

from __future__ import annotations

import csv
import io
from collections import defaultdict

from fastapi import APIRouter, Depends, Request
from fastapi.responses import HTMLResponse, JSONResponse, Response

from lfo.core.actions import ACTIONS
from lfo.evaluate import agreement, metrics
from lfo.review.store import Store
from lfo.review.validation import CHOICES, finite
from lfo.utils.errors import InputError

FORMAT = "lfo.review-results/1"
ANSWER_COLUMNS = ("answer_id", "experiment", "kind", "rater", "clip_a", "clip_b", "grade", "choice", "comment",
                  "wrong_step", "swapped", "seconds", "source", "created", "action", "agent", "model_version",
                  "model_version_b", "layout", "progress", "evaluator")
GRADE_COLUMNS = ("action", "agent", "model_version", "n_clips", "n_grades", "n_raters", "mean_grade", "sd_grade",
                 "disparity")


def results(store: Store) -> dict:
    """Every statistic of the issue, as plain JSON types."""
    rows = store.answer_rows()
    return {"format": FORMAT, "answers": len(rows), "raters": len({r["rater_id"] for r in rows}),
            "experiments": [{"id": e.id, "name": e.name, "kind": e.kind,
                             "answers": sum(r["experiment_id"] == e.id for r in rows)} for e in store.experiments()],
            "grade": _grade(rows), "which": _which(rows), "ab": _ab(rows)}


def _grade(rows: list[dict]) -> dict:
    grades = [dict(r, clip=r["clip_a"]) for r in rows if r["kind"] == "grade" and r["grade"] is not None]
    by_clip: dict[str, dict] = defaultdict(dict)
    meta: dict[str, dict] = {}
    for r in grades:
        by_clip[r["clip"]][r["rater"]] = r["grade"]
        meta[r["clip"]] = r
    clips = sorted(by_clip)
    mean = [sum(by_clip[c].values()) / len(by_clip[c]) for c in clips]
    correlation = {
        "progress": agreement.correlation([meta[c]["progress"] for c in clips], mean),
        "evaluator": agreement.correlation([meta[c]["evaluator"] for c in clips], mean),
    }
    per_action = {}
    for action in ACTIONS:
        idx = [i for i, c in enumerate(clips) if meta[c]["action"] == action]
        if idx:
            per_action[action] = {
                "progress": agreement.correlation([meta[clips[i]]["progress"] for i in idx], [mean[i] for i in idx]),
                "evaluator": agreement.correlation([meta[clips[i]]["evaluator"] for i in idx], [mean[i] for i in idx])}
    return {"n": len(grades), "groups": agreement.grade_summary(grades), "versus": _versus(clips, meta, mean),
            "disparity": agreement.rater_disparity(by_clip),
            "inter_rater_spearman": agreement.inter_rater_spearman(by_clip),
            "correlation": correlation, "correlation_per_action": per_action,
            "wrong_step_marks": sum(r["wrong_step"] is not None for r in grades)}


def _versus(clips: list[str], meta: dict, mean: list[float]) -> list[dict]:
    """Per action and model version: each clip's final progress against its mean grade, with
    Spearman (bootstrap 95 % interval) and Kendall's tau (:mod:`lfo.evaluate.grades`)."""
    from lfo.evaluate.grades import agreement as rank_agreement

    groups: dict[tuple, list[tuple[float, float]]] = defaultdict(list)
    for c, m in zip(clips, mean):
        if meta[c]["progress"] is not None:
            groups[(meta[c]["action"], meta[c]["model_version"])].append((float(meta[c]["progress"]), float(m)))
    out = []
    for (action, version), pts in sorted(groups.items(), key=lambda kv: (kv[0][0], str(kv[0][1]))):
        fig = rank_agreement([p for p, _ in pts], [g for _, g in pts])
        out.append({"action": action, "model_version": version, "progress": [p for p, _ in pts],
                    "mean_grade": [g for _, g in pts], "n": fig["n"], "spearman": finite(fig["spearman"]),
                    "ci95": [finite(v) for v in fig["ci95"]], "kendall": finite(fig["kendall"])})
    return out


def _which(rows: list[dict]) -> dict:
    answers = [r for r in rows if r["kind"] == "which" and r["choice"] in CHOICES]
    truth = [r["action"] for r in answers]
    chosen = [r["choice"] for r in answers]
    matrix = agreement.confusion_matrix(truth, chosen, ACTIONS, CHOICES)
    per_clip: dict[str, list[int]] = defaultdict(lambda: [0] * len(CHOICES))
    for r in answers:
        per_clip[r["clip_a"]][CHOICES.index(r["choice"])] += 1
    per_action = {}
    for i, action in enumerate(ACTIONS):
        n = int(matrix[i].sum())
        per_action[action] = {"n": n, "accuracy": float(matrix[i, i] / n) if n else None}
    return {"n": len(answers), "true_labels": list(ACTIONS), "answer_labels": list(CHOICES),
            "matrix": matrix.tolist(), "accuracy": agreement.accuracy(truth, chosen),
            "accuracy_without_none": agreement.accuracy(truth, chosen, ignore=("none",)),
            "chance": 1 / len(ACTIONS), "per_action": per_action,
            "fleiss_kappa": metrics.fleiss_kappa(list(per_clip.values())) if per_clip else None,
            "clips": len(per_clip)}


def _ab(rows: list[dict]) -> list[dict]:
    """Per experiment and version pair: how often the newer clip (clip_b) was preferred."""
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for r in rows:
        if r["kind"] == "ab" and r["choice"] is not None:
            groups[(r["experiment"], r["model_version"], r["model_version_b"])].append(r)
    out = []
    for (exp, old, new), rs in sorted(groups.items(), key=lambda kv: tuple(str(v) for v in kv[0])):
        wins = sum(r["choice"] == r["clip_b"] for r in rs)
        pref = agreement.preference(wins, len(rs))
        left = sum((r["choice"] == r["clip_b"]) == bool(r["swapped"]) for r in rs)
        out.append({"experiment": exp, "old": old, "new": new, "n": pref["n"], "new_preferred": wins,
                    "share_new": pref["share"], "ci95": pref["ci"], "left_chosen": left})
    return out


#: Leading characters that make a spreadsheet read a cell as a formula (CWE-1236).
FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def csv_cell(value) -> object:
    """A value for a CSV cell: "" for None; text that would start a formula gets a leading ``'``."""
    if value is None:
        return ""
    if isinstance(value, str) and value.startswith(FORMULA_START):
        return "'" + value
    return value


def answers_csv(store: Store) -> str:
    """Every answer, one row each (names and comments verbatim but for :func:`csv_cell`, CSV-quoted)."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(ANSWER_COLUMNS)
    for r in store.answer_rows():
        w.writerow([csv_cell(r[c]) for c in ANSWER_COLUMNS])
    return buf.getvalue()


def grades_csv(summary: dict) -> str:
    """Mean grade and disparity per action x agent x model version."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(GRADE_COLUMNS)
    for g in summary["grade"]["groups"]:
        w.writerow([csv_cell(round(g[c], 4) if isinstance(g[c], float) else g[c]) for c in GRADE_COLUMNS])
    return buf.getvalue()


def confusion_png(summary: dict) -> bytes:
    """The which-sentence confusion matrix as a small PNG (rows: true action; columns: answer)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    which = summary["which"]
    m = which["matrix"]
    fig = Figure(figsize=(5.2, 3.8), dpi=90)
    ax = fig.add_subplot()
    ax.imshow(m, cmap="Blues", vmin=0, vmax=max(1, max(max(row) for row in m)))
    ax.set_xticks(range(len(which["answer_labels"])), which["answer_labels"], rotation=30, ha="right")
    ax.set_yticks(range(len(which["true_labels"])), which["true_labels"])
    ax.set_xlabel("answered")
    ax.set_ylabel("shown (true action)")
    top = max(1, max(max(row) for row in m))
    for i, row in enumerate(m):
        for j, v in enumerate(row):
            ax.text(j, i, str(v), ha="center", va="center", color="white" if v > top / 2 else "black")
    acc = which["accuracy"]
    ax.set_title(f"Which sentence: n={which['n']}" + ("" if acc is None else f", accuracy {acc:.2f}"))
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


#: The experimenter's pages (where signing in with the token may lead).
PAGES = ("/results",)


def versus_png(summary: dict) -> bytes:
    """Final progress against mean grade, one panel per action, a colour per model version, with
    Spearman and its 95 % interval in each legend entry."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    groups = summary["grade"]["versus"]
    actions = sorted({g["action"] for g in groups}) or ["(no graded clips with progress)"]
    fig = Figure(figsize=(3.2 * len(actions), 3.2), dpi=90)
    axes = fig.subplots(1, len(actions), squeeze=False)[0]
    for ax, action in zip(axes, actions):
        for g in (g for g in groups if g["action"] == action):
            rho, (lo, hi) = g["spearman"], g["ci95"]
            label = f"{g['model_version'] or '–'}: n {g['n']}"
            if rho is not None:
                label += f", ρ {rho:.2f}" + (f" ({lo:.2f}–{hi:.2f})" if lo is not None else "")
            ax.scatter(g["mean_grade"], g["progress"], s=18, alpha=0.8, label=label)
        ax.set_xlim(-0.5, 10.5)
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel("mean grade")
        ax.set_title(action)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="lower right")
    axes[0].set_ylabel("final progress")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def router(store: Store, templates, require_experimenter) -> APIRouter:
    """The results routes, bound to ``store``; each calls ``require_experimenter(request)`` first
    (it raises Unauthorized), except that ``/results`` then shows the token form instead."""
    r = APIRouter(dependencies=[Depends(require_experimenter)])
    page = APIRouter()

    @page.get("/results", response_class=HTMLResponse)
    def results_page(request: Request):
        try:
            require_experimenter(request)
        except InputError:
            return templates.TemplateResponse(request, "experimenter.html", {}, status_code=401)
        return templates.TemplateResponse(request, "results.html", {"r": results(store), "actions": ACTIONS})

    @r.get("/api/results")
    def results_json():
        return JSONResponse(results(store))

    @r.get("/results/answers.csv")
    def answers_export():
        return Response(answers_csv(store), media_type="text/csv; charset=utf-8",
                        headers={"Content-Disposition": 'attachment; filename="answers.csv"'})

    @r.get("/results/grades.csv")
    def grades_export():
        return Response(grades_csv(results(store)), media_type="text/csv; charset=utf-8",
                        headers={"Content-Disposition": 'attachment; filename="grades.csv"'})

    @r.get("/results/versus.png")
    def versus():
        return Response(versus_png(results(store)), media_type="image/png")

    @r.get("/results/confusion.png")
    def confusion():
        return Response(confusion_png(results(store)), media_type="image/png")

    page.include_router(r)
    return page
