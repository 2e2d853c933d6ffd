"""Assemble the experiments' markdown document: header, summary, one section each."""

from __future__ import annotations

from collections.abc import Sequence

from executor.experiments.runs import Result, Settings, table, tick


def seed_span(seeds: Sequence[int]) -> str:
    """Describe a seed list briefly.

    >>> seed_span((0, 1, 2, 3))
    '0–3'
    >>> seed_span((4, 9))
    '4, 9'
    """
    if len(seeds) > 2 and list(seeds) == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}–{seeds[-1]}"
    return ", ".join(str(s) for s in seeds)


def report(
    results: Sequence[tuple[str, Result]],
    settings: Settings,
    *,
    command: str,
    when: str,
    load: str = "",
    seconds: float | None = None,
) -> str:
    """Return the whole document.

    Args:
        results: (name, result) pairs, in the order to show them.
        settings: What was run (seeds, modes, simulation seed).
        command: The command line that produced the document.
        when: The date and time of the run.
        load: The machine's load while it ran, if known.
        seconds: Wall-clock time of the run, if known.

    Returns:
        Markdown ending with a newline.
    """
    circumstances = [f"on {when}"]
    if seconds is not None:
        circumstances.append(f"in {seconds:.0f} s wall-clock")
    if load:
        circumstances.append(f"load average {load}")
    header = [
        "# Experiments",
        f"Produced by `{command}` {', '.join(circumstances)}. Do not edit by hand; "
        "run the command again. Every figure comes from runs made in-process "
        "through the public runner (`executor.runner.run_in_world`), scored after "
        "each run against the world's evaluator-only ground truth (never the "
        "percepts). "
        + (
            "The camera detector is each world's default, the pixel detector"
            if settings.detector is None
            else f"The camera detector is the `{settings.detector}` detector in "
            "every scenario world"
        )
        + " (`--detector`: `worlds/README.md`, Detectors).",
        f"Scenario experiments: {len(settings.seeds)} world seeds "
        f"({seed_span(settings.seeds)}) in the modes "
        f"{', '.join(f'`{m}`' for m in settings.modes)}; simulations: random "
        f"seed {settings.seed}.",
        table(
            ["experiment", "the seed claims", "measured", "met"],
            [
                [f"`{name}`", result.claim, result.measured(), tick(result.met)]
                for name, result in results
            ],
        ),
    ]
    sections = [result.markdown() for _, result in results]
    return "\n\n".join(header + sections) + "\n"
