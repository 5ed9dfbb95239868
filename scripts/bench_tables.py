#!/usr/bin/python3
"""Markdown tables of docs/performance.md from the JSON that `lcagent bench env --json` and
`lcagent bench train --json` print.

    lcagent bench env --json > env.json
    lcagent bench train --rewards env --policy-head grid --steps 100000 --eval-every 10 --json > env_grid.json
    scripts/bench_tables.py env.json env_grid.json ...

Each file is recognised by its keys: a `bench env` file gives the environment table, every
`bench train` file one row of the agent-loop table (in the order given).
"""
import json
import sys


def _spread(s):
    return f"{s['min']:,.0f} / {s['median']:,.0f} / {s['max']:,.0f}"


def env_table(j):
    rows = [("raw `mj_step` on the env's states", "raw_mj_step_per_s"),
            ("rendering alone (2 cameras)", "renders_per_s"),
            ("env steps, no rendering", "env_steps_per_s_no_render"),
            ("env steps, 2 cameras", "env_steps_per_s_rendered")]
    out = [f"| arm (steps/s; rendering: observations/s) | 1 thread min / median / max | "
           f"{j['threads']} threads min / median / max | scaling (medians) |",
           "| --- | --- | --- | --- |"]
    for name, key in rows:
        out.append(f"| {name} | {_spread(j[key]['1_thread'])} | {_spread(j[key]['n_threads'])} | "
                   f"x{j['scaling'][key]:.2f} |")
    ms = j["ms_per_env_step"]
    out.append("")
    out.append(f"Per env step (medians): {j['physics_steps_per_env_step']:.1f} physics steps, "
               f"{ms['physics_at_raw_rate']:.2f} ms at the raw rate; {j['observations_per_env_step']:.2f} "
               f"observations, {ms['rendering_alone']:.2f} ms rendering. Env step / its physics: "
               f"{j['env_over_physics']:.3f}x; rendered env step / (physics + rendering): "
               f"{j['rendered_env_over_physics_plus_rendering']:.3f}x.")
    return "\n".join(out)


TRAIN_HEADER = ("| task | rewards | head | eval every | sustained env steps/s | env alone (before, after) | ratio | "
                "round s min / median / max | growth | collect s (env, render, embed, policy actor-s) | BC s | "
                "eval s | checkpoint s |")


def train_row(j):
    p = j["phase_medians_per_round"]
    g = j["round_time_growth_last10_over_rounds_2_11"]
    before, after = j["env_alone_before_after"]
    task = {"Stack the red object on the blue object": "stack red on blue",
            "Stack all three objects": "Triple Stack"}.get(j["task"], j["task"])
    rs = j["round_s"]
    return (f"| {task} | {j['rewards']} | {j['policy_head']} | {j['eval_every']} | "
            f"{j['sustained_env_steps_per_s']:,.0f} | {j['env_alone_steps_per_s']:,.0f} ({before:,.0f}, {after:,.0f}"
            f"{', rendered' if j['env_alone_rendered'] else ''}) | **{j['sustained_over_env_alone']:.2f}** | "
            f"{rs['min']:.2f} / {rs['median']:.2f} / {rs['max']:.2f} | {'-' if g is None else f'{g:.2f}x'} | "
            f"{p['collect_s']:.2f} ({p['collect_env_actor_s']:.2f}, {p['collect_render_actor_s']:.2f}, "
            f"{p['collect_embed_actor_s']:.2f}, {p['collect_policy_actor_s']:.2f}) | {p['bc_s']:.2f} | "
            f"{p['eval_s_evaluated_rounds']:.2f} | {p['checkpoint_s']:.3f} |")


def main(paths):
    if not paths:
        sys.exit(__doc__)
    train = []
    for path in paths:
        try:
            with open(path) as f:
                j = json.load(f)
        except (OSError, ValueError) as e:
            sys.exit(f"{path}: not a bench JSON file ({e}); make one with `lcagent bench env|train --json > FILE`")
        if "raw_mj_step_per_s" in j:
            print(env_table(j) + "\n")
        elif "sustained_env_steps_per_s" in j:
            train.append(train_row(j))
        else:
            sys.exit(f"{path}: neither `bench env` nor `bench train` JSON")
    if train:
        print(TRAIN_HEADER)
        print("|" + " --- |" * TRAIN_HEADER.count(" | ") + " --- |")
        print("\n".join(train))


if __name__ == "__main__":
    main(sys.argv[1:])
