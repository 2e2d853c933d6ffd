"""The library scenario (seed 000, Sec. III): cataloguing books, Tasks 1-5 per book.

Its skills are :mod:`executor.scenarios.library.skills` (with the cart-holder
relation of :mod:`executor.scenarios.library.relation`); its anchoring
configuration is :data:`executor.scenarios.library.skills.ANCHORING`.
"""

from executor.arguments import count
from executor.scenario import Command, Experiment, RunOption, Scenario, worlds_folder

#: Bounds of the counts (``worlds.library.scenario``'s ``MAX_BOOKS`` and
#: ``MAX_CARTS``, which importing would load the simulator; a test keeps them equal).
MAX_BOOKS = 20
MAX_CARTS = 10

#: The flags' types: a count outside them is refused as the command line is read.
BOOKS = count(1, MAX_BOOKS)
CARTS = count(1, MAX_CARTS)

SCENARIO = Scenario(
    name="library",
    help="catalogue the books of a cart, Tasks 1-5 per book (seed 000, Sec. III)",
    world="worlds.library:LibraryWorld",
    figures="executor.scenarios.library.figures:figures",
    pddl=worlds_folder("library"),
    skills="executor.scenarios.library.skills:skill_set",
    anchoring="executor.scenarios.library.skills:ANCHORING",
    options={
        "books": RunOption(
            f"books per cart, {BOOKS.bounds()}", BOOKS, "n", metavar="N", sweep=3
        ),
        "carts": RunOption(
            f"carts, catalogued one after another, {CARTS.bounds()}",
            CARTS,
            "carts",
            metavar="K",
        ),
    },
    summary="executor.scenarios.library.summary:SUMMARY",
    commands=(
        Command(
            "variance",
            "relative-anchors paper, Section III: O2 variance over iterations",
            "executor.scenarios.library.variance_command:add_arguments",
            "executor.scenarios.library.variance_command:run",
        ),
    ),
    world_params={"n": 20},
    truth="executor.scenarios.library.truth:truth",
    experiments=(
        Experiment(
            "library",
            "seed 000, Sec. III, Table I: machine-vision operations per book and mode",
            "executor.scenarios.library.experiment:run",
        ),
        Experiment(
            "variance",
            "seed 000, Figs. 5-7: the book holder's variance through the relative "
            "anchor",
            "executor.scenarios.library.variance:run",
        ),
    ),
)
