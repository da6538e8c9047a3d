"""Task-graph rewards for GRPO (paper 3.1.3): R_fmt, R_node, R_edge, R_inst and R_total = their sum.

Built from the compiled reward spec (gtdomain.rewards.reward_spec). The hot loop is plain Python over
precomputed tables: a per-step-text cache (subtask index, canonical step, typed objects), successor bitmasks
for the edges, and per-env_objects / per-GT caches, so a batch is scored in one pass and shared by the four
TRL reward callables. Definitions of the corner cases (documented in docs/training.md):

- The completion is read exactly as the planner reads it (graphthink.plan): text past MAX_COMPLETION_CHARS is
  cut; R_fmt needs the contract regex `<think>…</think><answer>…</answer>`; without it, an `<answer>` found
  anywhere still yields the plan for the other rewards (R_fmt is then 0).
- A plan step is a node when it names a subtask with an admissible number of arguments (defaults may be left
  out). Only nodes carry objects; an unparsable item stays in the plan as a non-node.
- R_node: an object takes the meta-class of the parameter it fills; for a union (obj|mov) the first class of
  the union whose environment list holds it, else the first whose domain members hold it, else the union's
  first. O_S^c is a set (duplicates count once); default arguments count (HeatObject(Potato) uses a
  Microwave). Weights: 1/k over the k classes present. A plan with no object scores 0.
- R_edge: 0 for an empty plan; a one-step plan scores 1 iff the step is a node (the empty product times the
  node indicator).
- R_inst: canonical steps (graphthink.semantics.canonical) are compared; a critical step's `_` or omitted
  arguments match anything; an empty plan covers nothing, and a row without known critical steps has no
  coverage stage (only the exact match scores). Critical steps come from the row's `critical` column, else
  from the task type's critical subtasks instantiated on the row's GT plan.
- R_inst mode `goal` (ours, not the paper's): where the row carries its goal, a plan that reaches it in the
  type-level semantics from the row's env_objects (graphthink.simulate) scores as the exact match does (1.0).
  The GT plan is one of several right plans (which knife, where it is put down): without this, a group's
  advantages reward whichever right plan happens to make the GT's arbitrary choices.
- R_inst mode `goal_share` (ours): as `goal`, and an executable plan short of the goal scores the share of the
  goal's units that hold at its end (where that beats 0 or the critical coverage's 0.5), so that a plan which
  drops the goal's last step scores below one that takes it (VirtualHome: most rows' goals are reached by no
  sampled plan, and a binary R_inst leaves only the validity rewards, which shorter plans keep more easily).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from graphthink.plan import _ANSWER, _XML, MAX_COMPLETION_CHARS, Step, _step_from, completion_text
from graphthink.semantics import canonical
from graphthink.simulate import GoalAtom, simulate
from gtdomain.ir import Domain
from gtdomain.rewards import reward_spec

# The contract's own regexes (graphthink.plan): the rewards read a completion exactly as the planner does.
_SCAN = json.JSONDecoder().scan_once  # the C scanner behind json.loads, without its two regex passes
_JSON_WS = " \t\n\r"

COMPONENTS = ("fmt", "node", "edge", "inst")
INST_MODES = ("two_stage", "critical_only", "gt_only", "goal", "goal_share")
GOAL_MODES = ("goal", "goal_share")  # R_inst simulates the row's goal

# One entry per row of the paper's GRPO ablation table (tab:ablation_grpo).
ABLATIONS: dict[str, dict[str, Any]] = {
    "no_graph_reward": {"drop": ("node", "edge"), "label": "w/o R_node + R_edge"},
    "no_node": {"drop": ("node",), "label": "w/o R_node"},
    "no_edge": {"drop": ("edge",), "label": "w/o R_edge"},
    "no_inst": {"drop": ("inst",), "label": "w/o R_inst"},
    "no_fmt": {"drop": ("fmt",), "label": "w/o R_format"},
    "no_graph_prompt": {"prompt": "zero_shot", "label": "w/o Task-Graph Prompt"},
    "critical_only": {"inst": "critical_only", "label": "Critical-only R_inst"},
    "gt_only": {"inst": "gt_only", "label": "GT-only R_inst"},
}

_BAD = -1  # node index of a step that is not a node


@dataclass(frozen=True)
class Rewards:
    fmt: float
    node: float
    edge: float
    inst: float

    @property
    def total(self) -> float:
        return self.fmt + self.node + self.edge + self.inst


@dataclass(frozen=True, eq=False, slots=True)
class _StepInfo:
    node: int  # subtask index, or _BAD
    canon: tuple  # (action, *args) with defaults filled; raw text for unparsable items
    objects: tuple[tuple[tuple[str, ...], str], ...]  # ((param classes), object name)


@dataclass(frozen=True, eq=False, slots=True)
class _Plan:
    """What a plan's step list means independently of the row: its nodes, canonical steps, typed objects
    (deduplicated, in order) and R_edge."""

    infos: tuple[_StepInfo, ...]
    canon: tuple
    objects: tuple[tuple[tuple[str, ...], str], ...]
    edge: float


class _EnvView:
    """env_objects as sets, with a memo of (param classes, name) -> (class, name, valid)."""

    __slots__ = ("_members", "env", "memo", "nodes", "present", "sets", "source")

    def __init__(self, source: Any, members: Mapping[str, frozenset[str]]):
        self.source = source
        self.env = env = json.loads(source) if isinstance(source, str) else (source or {})
        self.sets = {c: frozenset(v or ()) for c, v in env.items()}
        self.present = frozenset().union(*self.sets.values())  # a listed Mug is heatable though listed as mov
        self.memo: dict[tuple[tuple[str, ...], str], tuple[str, str, bool]] = {}
        self.nodes: dict[tuple, float] = {}  # plan -> R_node in this environment
        self._members = members

    def resolve(self, key: tuple[tuple[str, ...], str]) -> tuple[str, str, bool]:
        classes, name = key
        for c in classes:
            if name in self.sets.get(c, ()) or (name in self.present and name in self._members.get(c, ())):
                out = (c, name, True)
                break
        else:
            cls = next((c for c in classes if name in self._members.get(c, ())), classes[0])
            out = (cls, name, False)
        self.memo[key] = out
        return out

    def node_reward(self, objects: tuple[tuple[tuple[str, ...], str], ...]) -> float:
        """R_node: per-class validity rate over the set of typed objects, classes weighted 1/k."""
        if not objects:
            return 0.0
        memo, resolve = self.memo, self.resolve
        seen = {memo.get(key) or resolve(key) for key in objects}
        total: dict[str, int] = {}
        valid: dict[str, int] = {}
        for cls, _name, ok in seen:
            total[cls] = total.get(cls, 0) + 1
            if ok:
                valid[cls] = valid.get(cls, 0) + 1
        return math.fsum(valid.get(c, 0) / n for c, n in total.items()) / len(total)  # any order: same float


class _Target:
    """A row's GT plan (canonical), critical patterns and goal (R_inst mode `goal`)."""

    __slots__ = ("crit", "goal", "gt", "initial", "inst")

    def __init__(self, gt: tuple, crit: tuple[tuple[str, tuple[tuple[int, str], ...], int], ...],
                 goal: tuple[GoalAtom, ...] = (), initial: tuple[tuple[str, ...], ...] = ()):
        self.gt = gt
        self.crit = crit
        self.goal = goal
        self.initial = initial  # the row's extra initial atoms (VirtualHome: plugged devices, posture)
        self.inst: dict[tuple, float] = {}  # plan (mode goal: plan, env) -> R_inst for this row


class RewardScorer:
    """Scores completions against rows; `score_batch` returns the four components per completion."""

    def __init__(self, domain: Domain, inst_mode: str = "two_stage", spec: dict | None = None, prefix: str = "",
                 stop: str = ""):
        if inst_mode not in INST_MODES:
            raise ValueError(f"unknown R_inst mode {inst_mode!r}; choose from {', '.join(INST_MODES)}")
        self.domain = domain
        self.spec = spec or reward_spec(domain)
        self.inst_mode = inst_mode
        self.prefix = prefix  # text the prompt already put at the start of the answer (e.g. "<think>")
        self.stop = stop  # read up to the first occurrence, as a generator stopping there would have emitted
        names = list(self.spec["subtasks"])
        self._index = {n: i for i, n in enumerate(names)}
        self._params = [
            (tuple(tuple(p["classes"]) for p in s["params"]), sum(p["default"] is None for p in s["params"]))
            for s in self.spec["subtasks"].values()
        ]
        self._succ = [0] * len(names)
        for src, dst in self.spec["edges"]:
            self._succ[self._index[src]] |= 1 << self._index[dst]
        self._members = {c: frozenset(m) for c, m in self.spec["metaclasses"].items()}
        self._steps: dict[str, _StepInfo] = {}
        self._plans: dict[tuple, _Plan] = {}
        self._envs: dict[int | str, _EnvView] = {}
        self._targets: dict[tuple, _Target] = {}
        self._memo: tuple | None = None

    # ------------------------------------------------------------ caches (off the hot path after warm-up)

    def _step_info(self, step: Step | None, raw: str) -> _StepInfo:
        if step is None:
            return _StepInfo(_BAD, ("?", raw), ())
        idx = self._index.get(step.action, _BAD)
        if idx == _BAD:
            return _StepInfo(_BAD, (step.action, *step.args), ())
        classes, required = self._params[idx]
        if not required <= len(step.args) <= len(classes):
            return _StepInfo(_BAD, (step.action, *step.args), ())
        canon = canonical(self.domain, step)
        return _StepInfo(idx, (canon.action, *canon.args), tuple(zip(classes, canon.args, strict=True)))

    def _info(self, item: Any) -> _StepInfo:
        if type(item) is str:
            info = self._steps.get(item)
            if info is None:
                if len(self._steps) > 200_000:
                    self._steps.clear()
                info = self._steps[item] = self._step_info(Step.parse(item), item)
            return info
        return self._step_info(_step_from(item), json.dumps(item)[:80])

    def _env(self, env: Any) -> _EnvView:
        """Cached per env_objects: by identity for a dict, by content for a JSON string."""
        key = env if type(env) is str else id(env)
        view = self._envs.get(key)
        if view is None or (view.source is not env and type(env) is not str):
            if len(self._envs) > 4096:
                self._envs.clear()
            view = _EnvView(env, self._members)
            self._envs[key] = view
        return view

    def _canon_plan(self, items: Sequence[Any]) -> tuple:
        return tuple(self._info(i).canon for i in items)

    def _critical_from_gt(self, task_type: str | None, gt: tuple) -> tuple:
        task = self.spec["tasks"].get(task_type or "")
        if task is None:
            return ()
        out = []
        for crit in task["critical"]:
            step = next((s for s in gt if s[0] == crit["subtask"]), None)
            if step is None:
                continue
            args = tuple(None if a == "_" else v for a, v in zip(crit["args"], step[1:], strict=False))
            out.append((crit["subtask"], args))
        return tuple(out)

    def _target(self, gt_plan: Any, critical: Any, task_type: str | None, goal: Any = None,
                initial: Any = None) -> _Target:
        gt_items = tuple(gt_plan or ())
        crit_items = None if critical is None else tuple(critical)
        goal_key = goal if goal is None or type(goal) is str else json.dumps(goal, sort_keys=True)
        initial_key = initial if initial is None or type(initial) is str else json.dumps(initial)
        try:
            key = (gt_items, crit_items, task_type, goal_key, initial_key)
            hash(key)
        except TypeError:
            key = (json.dumps(gt_items), json.dumps(crit_items), task_type, goal_key, initial_key)
        target = self._targets.get(key)
        if target is None:
            if len(self._targets) > 65_536:
                self._targets.clear()
            gt = self._canon_plan(gt_items)
            if crit_items is None:
                crit = self._critical_from_gt(task_type, gt)
            else:
                crit = []
                for c in crit_items:
                    s = _step_from(c)
                    if s is not None:
                        crit.append((s.action, tuple(None if a in ("_", "*") else a for a in s.args)))
                crit = tuple(crit)
            atoms = () if goal_key is None else tuple(GoalAtom.from_json(g) for g in json.loads(goal_key))
            extra = () if initial_key is None else tuple(tuple(a) for a in json.loads(initial_key))
            target = self._targets[key] = _Target(gt, tuple(
                (action, tuple((i + 1, a) for i, a in enumerate(args) if a is not None),
                 max((i + 1 for i, a in enumerate(args) if a is not None), default=0))
                for action, args in crit), atoms, extra)
        return target

    # ------------------------------------------------------------ hot loop

    def score_one(self, completion: Any, env: Any, gt_plan: Any, critical: Any = None,
                  task_type: str | None = None, goal: Any = None, initial: Any = None) -> Rewards:
        return Rewards(*self._score(completion, self._env(env),
                                    self._target(gt_plan, critical, task_type, goal, initial)))

    def _score(self, completion: Any, view: _EnvView, target: _Target) -> tuple[float, float, float, float]:
        text = completion if type(completion) is str else completion_text(completion)
        if self.prefix:
            text = self.prefix + text
        if self.stop:
            cut = text.find(self.stop)
            if cut >= 0:
                text = text[:cut + len(self.stop)]
        if len(text) > MAX_COMPLETION_CHARS:
            text = text[:MAX_COMPLETION_CHARS]
        m = _XML.match(text)
        if m is None:
            m = _ANSWER.search(text)
            if m is None:
                return 0.0, 0.0, 0.0, 0.0
            xml = False
        else:
            xml = True
        answer = m.group("answer").strip(_JSON_WS)
        try:
            data, end = _SCAN(answer, 0)
        except (ValueError, StopIteration, RecursionError):
            return (0.5 if xml else 0.0), 0.0, 0.0, 0.0
        if end != len(answer):  # trailing text after the JSON value: json.loads rejects it too
            return (0.5 if xml else 0.0), 0.0, 0.0, 0.0
        if type(data) is not dict or "high_level" not in data:
            return (0.5 if xml else 0.0), 0.0, 0.0, 0.0
        fmt = 1.0 if xml else 0.0
        items = data["high_level"]
        if type(items) is not list or not items:
            return fmt, 0.0, 0.0, 0.0
        try:  # content-addressed: a plan seen before (any completion, any row) is not re-analysed
            key: tuple | None = tuple(items)
            plan = self._plans.get(key)
        except TypeError:  # steps written as lists/objects
            key, plan = None, None
        if plan is None:
            plan = self._plan(items)
            if key is not None:
                if len(self._plans) > 100_000:
                    self._plans.clear()
                self._plans[key] = plan
        node = view.nodes.get(key) if key is not None else None
        if node is None:
            node = view.node_reward(plan.objects)
            if key is not None:
                view.nodes[key] = node
        # R_inst depends on the scene only in the goal modes (the goal is simulated there)
        memo_key = key if key is None or self.inst_mode not in GOAL_MODES else \
            (key, view.source if type(view.source) is str else id(view))
        inst = target.inst.get(memo_key) if memo_key is not None else None
        if inst is None:
            inst = self._inst(plan, target, view)
            if memo_key is not None:
                target.inst[memo_key] = inst
        return fmt, node, plan.edge, inst

    def _plan(self, items: list) -> _Plan:
        cache, slow = self._steps, self._info
        infos = []
        for item in items:
            info = cache.get(item) if type(item) is str else None
            infos.append(info if info is not None else slow(item))
        # R_edge: product over adjacent pairs of [both nodes] x [edge]
        succ = self._succ
        prev = infos[0].node
        edge = 0.0 if prev == _BAD else 1.0
        if edge:
            for info in infos[1:]:
                cur = info.node
                if cur == _BAD or not (succ[prev] >> cur) & 1:
                    edge = 0.0
                    break
                prev = cur
        objects = tuple(dict.fromkeys(k for info in infos for k in info.objects))
        return _Plan(tuple(infos), tuple(info.canon for info in infos), objects, edge)

    def _inst(self, plan: _Plan, target: _Target, view: _EnvView) -> float:
        """R_inst: exact GT match (1.0) or coverage of every critical step (0.5); ablation modes; `goal`: a plan
        reaching the row's goal counts as the exact match; `goal_share`: an executable plan that reaches part of
        it scores the share of the goal's units that hold at its end, if that beats the two-stage value."""
        mode = self.inst_mode
        if mode != "critical_only" and plan.canon == target.gt:
            return 1.0
        share = 0.0
        if mode in GOAL_MODES and target.goal and all(i.node != _BAD for i in plan.infos):
            steps = [Step(i.canon[0], tuple(i.canon[1:])) for i in plan.infos]
            trace = simulate(self.domain, view.env, steps, target.goal, extra=target.initial)
            if trace.success:
                return 1.0
            if mode == "goal_share" and trace.executable and trace.goal is not None and trace.goal.units:
                share = trace.goal.achieved / trace.goal.units
        if mode == "gt_only" or not self._covers(plan.infos, target.crit):
            return share
        return 1.0 if mode == "critical_only" else max(0.5, share)

    @staticmethod
    def _covers(infos: tuple[_StepInfo, ...], crit: tuple) -> bool:
        """Every critical step matched by some node step of the plan (unnamed args match anything)."""
        if not crit:
            return False
        for action, named, width in crit:
            for info in infos:
                step = info.canon
                if step[0] == action and info.node != _BAD and len(step) > width:
                    for i, a in named:
                        if step[i] != a:
                            break
                    else:
                        break
            else:
                return False
        return True

    def score_batch(self, completions: Sequence[Any], env_objects: Sequence[Any], gt_plan: Sequence[Any],
                    critical: Sequence[Any] | None = None, task_type: Sequence[Any] | None = None,
                    goal: Sequence[Any] | None = None,
                    initial: Sequence[Any] | None = None) -> list[tuple[float, float, float, float]]:
        """The four components for each completion; memoised on the identity of the batch (TRL calls each
        reward function with the same lists, so the batch is parsed once)."""
        memo = self._memo
        if memo is not None and memo[0] is completions and memo[1] is env_objects and memo[2] is gt_plan \
                and memo[3] is critical and memo[4] is task_type and memo[5] is goal and memo[6] is initial:
            return memo[7]
        n = len(completions)
        crit = critical if critical is not None else [None] * n
        types = task_type if task_type is not None else [None] * n
        goals = goal if goal is not None else [None] * n
        initials = initial if initial is not None else [None] * n
        env_of, target_of, score = self._env, self._target, self._score
        out = [score(c, env_of(e), target_of(g, k, t, o, x))
               for c, e, g, k, t, o, x in zip(completions, env_objects, gt_plan, crit, types, goals, initials,
                                              strict=True)]
        self._memo = (completions, env_objects, gt_plan, critical, task_type, goal, initial, out)
        return out

    def totals(self, completions: Sequence[Any], env_objects: Sequence[Any], gt_plan: Sequence[Any],
               critical: Sequence[Any] | None = None, task_type: Sequence[Any] | None = None) -> list[float]:
        """R_total per completion."""
        return [a + b + c + d for a, b, c, d in self.score_batch(completions, env_objects, gt_plan, critical,
                                                                 task_type)]


class RewardFunction:
    """One component as a TRL reward function: f(prompts, completions, **columns) -> list[float]."""

    def __init__(self, scorer: RewardScorer, component: str):
        self.scorer = scorer
        self.component = component
        self.index = COMPONENTS.index(component)
        self.__name__ = f"r_{component}"

    def __call__(self, prompts: Sequence[Any] | None = None, completions: Sequence[Any] = (),
                 env_objects: Sequence[Any] | None = None, gt_plan: Sequence[Any] | None = None,
                 critical: Sequence[Any] | None = None, task_type: Sequence[Any] | None = None,
                 goal: Sequence[Any] | None = None, initial: Sequence[Any] | None = None,
                 **kwargs: Any) -> list[float]:
        n = len(completions)
        if env_objects is None:
            raise ValueError(f"{self.__name__}: the dataset needs an 'env_objects' column")
        if gt_plan is None:
            gt_plan = [()] * n
        i = self.index
        return [s[i] for s in self.scorer.score_batch(completions, env_objects, gt_plan, critical, task_type, goal,
                                                      initial)]

    def __repr__(self) -> str:
        return f"<reward {self.__name__} ({self.scorer.inst_mode})>"


def ablation_settings(ablation: str | None) -> dict[str, Any]:
    """The settings of an ablation row (None: full GRPO): dropped components, R_inst mode, prompt strategy."""
    if ablation in (None, "", "full"):
        return {"drop": (), "inst": "two_stage", "prompt": "task_graph", "label": "Full GRPO"}
    if ablation not in ABLATIONS:
        raise ValueError(f"unknown ablation {ablation!r}; choose from full, {', '.join(ABLATIONS)}")
    row = ABLATIONS[ablation]
    return {"drop": row.get("drop", ()), "inst": row.get("inst", "two_stage"),
            "prompt": row.get("prompt", "task_graph"), "label": row["label"]}


def reward_functions(domain: Domain, ablation: str | None = None, completion_prefix: str = "",
                     stop_text: str = "", inst_mode: str | None = None) -> dict[str, Callable[..., list[float]]]:
    """The TRL reward functions of an ablation row, by name (r_fmt, r_node, r_edge, r_inst); TRL sums them.
    `completion_prefix`: answer text the prompt already contains (an assistant prefill such as "<think>"),
    put back in front of each completion before scoring. `stop_text`: score each completion up to its first
    occurrence (the planner's generation stops at "</answer>"; TRL's generate cannot stop on a string).
    `inst_mode` overrides the ablation row's R_inst mode (INST_MODES)."""
    settings = ablation_settings(ablation)
    scorer = RewardScorer(domain, inst_mode=inst_mode or settings["inst"], prefix=completion_prefix, stop=stop_text)
    return {f"r_{c}": RewardFunction(scorer, c) for c in COMPONENTS if c not in settings["drop"]}


def score(domain: Domain, completion: Any, env_objects: Mapping[str, Sequence[str]], gt_plan: Sequence[Any],
          critical: Sequence[Any] | None = None, task_type: str | None = None, inst_mode: str = "two_stage",
          goal: Sequence[Any] | None = None) -> Rewards:
    """All four rewards of one completion (convenience; batch scoring goes through RewardScorer)."""
    return RewardScorer(domain, inst_mode).score_one(completion, env_objects, gt_plan, critical, task_type, goal)
