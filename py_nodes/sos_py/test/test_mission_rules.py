"""The claim, hint and rule-out rules (mission/rules.py), one row per case seen in missions."""
import pytest

from sos_py.mission.rules import (BLIND, CLAIM, DIRECT, ERROR, HINT, OTHER, VIEWPOINT, Look, LookRules, RuleOut,
                                  judge)

Q3 = ("shampoo_bottle", "cookie_pack", "tool_pack")
RULES = LookRules()


def look(how, label, p, n, remaining=Q3, **kw):
    probs = kw.pop("probabilities", {label: p} if label else {})
    return Look(how, label, p, probs, n, kw.pop("failed", False), tuple(remaining), Q3, **kw)


CASES = [
    # (case, look, kind, query, rule_out)
    ("a clear look from a viewpoint naming a query claims it",
     look(VIEWPOINT, "tool_pack", 0.8, 900), CLAIM, "tool_pack", set()),
    ("18 points 1 m from any object read as the cookie pack at p 0.95: no claim from a handful",
     look(VIEWPOINT, "cookie_pack", 0.95, 18), HINT, "cookie_pack", set()),
    ("192 points of a soda can read as the shampoo bottle at p 0.88 (a false claim before): a hint",
     look(VIEWPOINT, "shampoo_bottle", 0.88, 192), HINT, "shampoo_bottle", set()),
    ("238 points read as the shampoo bottle at p 0.90: still below the sparse claim probability",
     look(VIEWPOINT, "shampoo_bottle", 0.90, 238), HINT, "shampoo_bottle", set()),
    ("a sparse look sure enough claims",
     look(VIEWPOINT, "shampoo_bottle", 0.97, 300), CLAIM, "shampoo_bottle", set()),
    ("171 points of a tool pack read as a juice box at p 0.72: a sparse look rules nothing out",
     look(VIEWPOINT, "juice_box", 0.72, 171), OTHER, None, set()),
    ("a glue stick read at p 0.98 from as few points: sure, so ruled out (else visited three times)",
     look(VIEWPOINT, "glue_stick", 0.98, 171), OTHER, None, set(Q3)),
    ("a clear look confidently of another class rules every query left out",
     look(VIEWPOINT, "soda_can", 0.7, 800), OTHER, None, set(Q3)),
    ("from a viewpoint planned to see it, no return near the blob: nothing is there",
     look(VIEWPOINT, None, 0.0, 0), OTHER, None, set(Q3)),
    ("160 points of a cookie pack read as a shampoo bottle at p 0.93 from a direct look (< C_t): "
     "no rule-out (it lost the cookie pack for good)",
     look(DIRECT, "shampoo_bottle", 0.93, 160, remaining=("cookie_pack", "tool_pack")), OTHER, None, set()),
    ("a direct look with no return there: no evidence", look(DIRECT, None, 0.0, 0), BLIND, None, set()),
    ("the recognizer could not run: no evidence",
     look(VIEWPOINT, None, 0.0, 0, failed=True), ERROR, None, set()),
    ("a sparse direct look naming a query: a hint to confirm from a viewpoint",
     look(DIRECT, "tool_pack", 0.9, 300), HINT, "tool_pack", set()),
    ("a clear direct look against the far guess (EP 0.05): a hint, not a claim",
     look(DIRECT, "tool_pack", 0.9, 900, label_ep=0.05), HINT, "tool_pack", set()),
    ("a clear direct look agreeing with the far guess claims",
     look(DIRECT, "tool_pack", 0.9, 900, label_ep=0.6), CLAIM, "tool_pack", set()),
    ("without a far guess a clear direct look claims whatever the EP",
     look(DIRECT, "tool_pack", 0.9, 900, label_ep=0.05, uses_far_guess=False), CLAIM, "tool_pack", set()),
]


@pytest.mark.parametrize("case,lk,kind,query,rule_out", CASES, ids=[c[0][:60] for c in CASES])
def test_verdicts(case, lk, kind, query, rule_out):
    v = judge(lk, RULES)
    assert v.kind == kind, case
    assert v.query == query, case
    assert set(v.rule_out) == rule_out, case


def test_failed_looks_lower_every_query_left_by_the_looks_rb():
    v = judge(look(VIEWPOINT, "soda_can", 0.5, 800, rb={"tool_pack": 0.9}), RULES)
    assert v.kind == OTHER and not v.rule_out          # p 0.5 < accept: not confidently other
    assert v.fail_rb == {"shampoo_bottle": RULES.direct_failure_rb, "cookie_pack": RULES.direct_failure_rb,
                         "tool_pack": 0.9}


def test_a_claim_makes_no_failure_update_a_sparse_hint_does():
    assert judge(look(VIEWPOINT, "tool_pack", 0.8, 900), RULES).fail_rb == {}
    assert set(judge(look(VIEWPOINT, "tool_pack", 0.8, 200), RULES).fail_rb) == set(Q3)


@pytest.mark.parametrize("case,by,n,p,lifted", [
    ("250 points of a tool pack read as a soap bar at p 0.95 ruled it out; 1033 points from the next "
     "stop read it as the tool pack at p 0.82: the clearer look lifts the rule-out",
     RuleOut(250, 0.95, True), 1033, 0.82, True),
    ("1175 points of a cookie pack read as the shampoo bottle (found before) at p 0.61; then 814 read "
     "it as the cookie pack at p 0.97: the surer look lifts it",
     RuleOut(1175, 0.61, False), 814, 0.97, True),
    ("a clear rule-out at p 0.9 stands against a less sure look from fewer points",
     RuleOut(1200, 0.9, False), 900, 0.8, False),
])
def test_a_clearer_or_surer_direct_look_lifts_a_rule_out(case, by, n, p, lifted):
    lk = look(DIRECT, "tool_pack", p, n, ruled_out=frozenset(Q3), ruled_out_by=by, label_ep=0.6)
    v = judge(lk, RULES)
    assert (v.lift == "tool_pack") == lifted, case
    assert v.kind == (CLAIM if lifted else HINT), case     # still ruled out: EP 0 against far


def test_a_direct_look_giving_a_query_weight_hints_at_it():
    # "a tool box, or the tool pack": the far guess gave the tool pack nothing
    lk = look(DIRECT, "tool_box", 0.55, 900, probabilities={"tool_box": 0.55, "tool_pack": 0.4,
                                                            "cookie_pack": 0.05})
    v = judge(lk, RULES)
    assert v.kind == OTHER and v.weights == {"tool_pack": 0.4}
    assert judge(look(VIEWPOINT, "tool_box", 0.55, 900, probabilities=lk.probabilities), RULES).weights == {}


@pytest.mark.parametrize("n,probability,why", [
    (60, 0.97, "only 60 points"),
    (300, 0.8, "only 300 points at p < 0.95"),
])
def test_a_hint_says_why_it_is_no_claim(n, probability, why):
    v = judge(look(VIEWPOINT, "tool_pack", probability, n), RULES)
    assert v.kind == HINT and v.why == why


def test_a_camera_that_gave_nothing_is_no_evidence_and_no_recognizer_fault():
    # a second goal facing a wall: "the cloud has no finite point (all NaN)" ended a mission as
    # three recognizer failures in a row
    v = judge(look(VIEWPOINT, None, 0.0, 0, failed=True, blind=True), RULES)
    assert v.kind == BLIND and not v.fail_rb and not v.rule_out
