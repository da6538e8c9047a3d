"""The closed loop (paper 3.3): plan -> execute -> events -> replan, in the symbolic ALFRED world.

    cfg = LoopConfig()                                     # full system; see ABLATIONS for the paper's rows
    trace = run_episode(domain, vocab, episode, Replanner(domain), cfg)
    trace.success, trace.gc, trace.replans, trace.steps, trace.reason

Every low-level action goes through an observing proxy of the world, so the scene-graph memory captures
views (45° rule), candidate triples and interactions as they happen. After each subtask the replanner is
asked (subtask-completion trigger) and every escalated executor event calls it too (low-level-error
trigger); each trigger can be switched off. A run is bounded: at most `max_subtasks` executed subtasks,
the executor's low-level step budget, and the replanner's revision budget; the reason it stopped is kept.

The low-level policy here does not open closed containers while searching (the executor's
`search_closed=False`): as in the paper, looking inside the fridge for a missing potato is a replanning
decision (Fig. "error-triggered replanning"), so the executor's not-found event reaches the replanner.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from graphthink.ablations import ABLATIONS, LoopConfig, ablation
from graphthink.envs.alfred import Action, AlfredWorld, Feedback, PerceptionNoise
from graphthink.executor import BUDGET, OPEN, ExecutionEvent, Executor, SubtaskResult
from graphthink.memory.alfred import WorldPerception
from graphthink.memory.graph import Change
from graphthink.memory.memory import SceneGraphMemory, build_memory
from graphthink.memory.vocab import Vocabulary
from graphthink.plan import Step
from graphthink.replanning.decision import LOW_LEVEL_ERROR, SUBTASK_DONE, Decision, Trigger
from graphthink.replanning.replanner import Replanner
from gtdomain.ir import Domain

__all__ = ["ABLATIONS", "Episode", "LoopConfig", "Trace", "ablation", "make_executor", "run_episode"]


@dataclass(frozen=True)
class Episode:
    """One task in one world. `plan` is the initial high-level plan (from whatever planner); an empty
    `task_type` (a free instruction) means there is no goal to check."""

    id: str
    instruction: str
    floor_plan: str
    seed: int
    task_type: str
    task_args: Mapping[str, str]
    plan: tuple[Step, ...]
    noise: PerceptionNoise | None = None
    category: str = ""


@dataclass
class SubtaskRecord:
    index: int
    step: str
    ok: bool
    actions: list[dict]
    event: dict | None = None
    scene_changes: list[str] = field(default_factory=list)
    decision: dict | None = None


@dataclass
class Trace:
    episode: str
    instruction: str
    config: dict
    initial_plan: list[str]
    subtasks: list[SubtaskRecord] = field(default_factory=list)
    final_plan: list[str] = field(default_factory=list)
    success: bool = False
    gc: float = 0.0
    replans: int = 0
    steps: int = 0
    reason: str = ""
    goal_checked: bool = True  # False for a free instruction: success means the plan ran to its end
    scene_graph: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {
            "episode": self.episode, "instruction": self.instruction, "config": self.config,
            "initial_plan": self.initial_plan, "final_plan": self.final_plan, "success": self.success,
            "goal_checked": self.goal_checked, "gc": round(self.gc, 4), "replans": self.replans,
            "steps": self.steps, "reason": self.reason,
            "subtasks": [vars(s) for s in self.subtasks], "scene_graph": self.scene_graph,
        }


class ObservedWorld:
    """The world as the executor sees it, with every action reported to `hook` (reads pass through)."""

    def __init__(self, world: AlfredWorld, hook: Callable[[Feedback], None]) -> None:
        self._world, self._hook = world, hook

    def step(self, action: Action) -> Feedback:
        fb = self._world.step(action)
        self._hook(fb)
        return fb

    def __getattr__(self, name: str):
        return getattr(self._world, name)


def make_executor(world: ObservedWorld | AlfredWorld, domain: Domain, cfg: LoopConfig) -> Executor:
    return Executor(world, domain, memory=cfg.executor_memory, step_budget=cfg.step_budget,  # type: ignore[arg-type]
                    search_closed=cfg.search_closed)


def _type_of(world: AlfredWorld, name: str) -> str:
    return world.type_of(name) if "|" in name else name


def trigger_from_event(ev: ExecutionEvent, index: int, step: Step, world: AlfredWorld) -> Trigger:
    """An executor event as a replanning trigger; the failing object type is read from the failed action."""
    target = ""
    parsed = Step.parse(ev.action) if ev.action else None
    if parsed is not None and parsed.args:
        target = _type_of(world, parsed.args[0])
    return Trigger(LOW_LEVEL_ERROR, index, step, ev.message, f"{ev.kind}/{ev.error}".strip("/"), target)


class _Recorder:
    """Feeds the scene-graph memory from the executor's actions and keeps the changes for the trace."""

    def __init__(self, world: AlfredWorld, memory: SceneGraphMemory, perception: WorldPerception,
                 on_action: Callable[[Feedback, list[Change]], None] | None) -> None:
        self.world, self.memory, self.perception, self.on_action = world, memory, perception, on_action
        self.changes: list[Change] = []
        self.opened: list[str] = []

    def __call__(self, fb: Feedback) -> None:
        changes: list[Change] = []
        a, w = fb.action, self.world
        if fb.ok:
            if a.name == "GotoLocation":
                self.perception.facing = a.target if "|" in a.target else None
            elif a.name == "PickupObject" and w.held:
                changes += self.memory.interact(a.name, w.held, w.type_of(w.held))
            elif a.name == "PutObject" and fb.parent:
                oid = a.target if "|" in a.target else None
                if oid:
                    changes += self.memory.interact(a.name, oid, w.type_of(oid), fb.parent, w.type_of(fb.parent))
            elif "|" in a.target:
                changes += self.memory.interact(a.name, a.target, w.type_of(a.target))
                if a.name == OPEN:
                    self.opened.append(a.target)
            changes += self.memory.observe(self.perception.look())
        self.changes += changes
        if self.on_action is not None:
            self.on_action(fb, changes)


def run_episode(domain: Domain, vocab: Vocabulary, episode: Episode, replanner: Replanner | None,
                cfg: LoopConfig, on_action: Callable[[Feedback, list[Change]], None] | None = None,
                on_subtask: Callable[[SubtaskRecord], None] | None = None) -> Trace:
    """Run one episode to success, failure or a bound; the trace says what happened and why it stopped."""
    world = AlfredWorld.from_floor_plan(episode.floor_plan, episode.seed, episode.noise)
    env_objects = world.env_objects(domain)
    perception = WorldPerception(world)
    memory = build_memory(vocab, episode.instruction, [t for ts in env_objects.values() for t in ts],
                          max_nodes=cfg.max_nodes, reobserve=perception.reobserve)
    recorder = _Recorder(world, memory, perception, on_action)
    executor = make_executor(ObservedWorld(world, recorder), domain, cfg)
    executor.relate(episode.plan)
    if replanner is not None:
        replanner.reset()
    trace = Trace(episode.id, episode.instruction, {k: v for k, v in vars(cfg).items()},
                  [s.text() for s in episode.plan])
    memory.observe(perception.look())
    plan = list(episode.plan)
    i = executed = 0
    reason = ""
    while True:
        if i >= len(plan):
            reason = "plan finished" if executed else "the initial plan is empty"
            break
        if executed >= cfg.max_subtasks:
            reason = f"gave up: {cfg.max_subtasks} subtasks executed without finishing the plan"
            break
        recorder.changes = []
        res = executor.run_subtask(plan[i], executed)
        executed += 1
        for box in recorder.opened:
            memory.mark_searched(box)
            box_type = world.type_of(box)
            if replanner is not None and box_type not in memory.closed_containers():
                replanner.rules.searched.add(box_type)  # every known instance of the type is opened now
        recorder.opened = []
        rec = _record(res, recorder.changes)
        trace.subtasks.append(rec)
        decision: Decision | None = None
        if res.ok:
            i += 1
            if cfg.replan_high and replanner is not None:
                decision = replanner.decide(Trigger(SUBTASK_DONE, i - 1, plan[i - 1], "completed"),
                                            episode.instruction, episode.plan, plan, memory, env_objects)
                if decision.verdict == "revise":
                    plan = plan[:i] + list(decision.plan)
                    executor.relate(decision.plan)
        else:
            ev = res.event
            assert ev is not None
            if ev.kind == BUDGET:
                reason = f"gave up: {ev.message}"
            elif not cfg.replan_low or replanner is None:
                reason = f"failed at {plan[i].text()}: {ev.message} (no low-level replanning)"
            else:
                decision = replanner.decide(trigger_from_event(ev, i, plan[i], world), episode.instruction,
                                            episode.plan, plan, memory, env_objects)
                if decision.verdict == "revise":
                    plan = plan[:i] + list(decision.plan)
                    executor.relate(decision.plan)
                    if "look again" in decision.reason:
                        executor.looked.clear()  # the policy's "already searched" marks: search afresh
                else:
                    reason = f"gave up at {plan[i].text()}: {decision.reason}"
        if decision is not None:
            rec.decision = decision.to_json()
        if on_subtask is not None:
            on_subtask(rec)
        if reason:
            break
    if episode.task_type:
        report = world.check_goal(domain.task_by_name[episode.task_type], dict(episode.task_args))
        trace.success, trace.gc = report.success, report.gc
        reason += "" if report.success else "; goal not reached"
    else:
        trace.goal_checked = False
        trace.success = reason == "plan finished"
    trace.final_plan = [s.text() for s in plan]
    trace.replans = replanner.revisions if replanner is not None else 0
    trace.steps = len(executor.trace)
    trace.reason = reason
    trace.scene_graph = memory.to_json()
    return trace


def _record(res: SubtaskResult, changes: Sequence[Change]) -> SubtaskRecord:
    actions = [{"action": t.action.text(), "ok": t.feedback.ok, "message": t.feedback.message,
                "recovery": t.recovery} for t in res.actions]
    event = None
    if res.event is not None:
        ev = res.event
        event = {"kind": ev.kind, "error": ev.error, "message": ev.message, "action": ev.action}
    return SubtaskRecord(res.index, res.step.text(), res.ok, actions, event, [c.text() for c in changes])
