"""The planner: an instruction in, its ordered sub-goal captions out."""

from lcagent import _lcagent


def plan(instruction, backend="template", model_dir=""):
    """Decomposes `instruction` into sub-goals; returns a dict: subgoals (captions, in order),
    raw_text (the backend's output), unmapped (items that map onto no caption), backend, model.

    backend: "template" (built in), "t5" (model_dir: a T5 model directory) or "http"."""
    if not isinstance(instruction, str):
        raise TypeError(f"instruction must be a str, not {type(instruction).__name__}")
    return _lcagent.plan(instruction, backend, model_dir)
