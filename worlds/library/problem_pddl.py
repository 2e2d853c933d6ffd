"""Generate the library scenario's PDDL problem for any number of books and carts."""

from __future__ import annotations


def library_problem(n_books: int, carts: int = 1) -> str:
    """Return the PDDL problem text for ``carts`` carts of ``n_books`` books each.

    Cart ``k`` (``cart-load k``) holds books ``(k-1)·n+1 .. k·n`` on its first
    shelf; the first cart stands at the start, the next one comes when the robot
    replaces the finished one (``replace-cart``).

    Args:
        n_books: Books per cart, at least 1.
        carts: Number of carts, at least 1.

    Raises:
        ValueError: if ``n_books`` < 1 or ``carts`` < 1.

    >>> "book3" in library_problem(3) and "book4" not in library_problem(3)
    True
    >>> "(next-cart load1 load2)" in library_problem(1, carts=2)
    True
    """
    if n_books < 1:
        raise ValueError(f"the library needs at least 1 book, got {n_books}")
    if carts < 1:
        raise ValueError(f"the library needs at least 1 cart, got {carts}")
    loads = [f"load{k}" for k in range(1, carts + 1)]
    books = {
        load: [f"book{k * n_books + i}" for i in range(1, n_books + 1)]
        for k, load in enumerate(loads)
    }
    every = [b for load in loads for b in books[load]]
    init = " ".join(
        f"(on-cart {b} {load}) (on-shelf1 {b}) (closed {b})"
        for load in loads
        for b in books[load]
    )
    order = " ".join(
        f"(next-cart {a} {b})" for a, b in zip(loads[:-1], loads[1:], strict=True)
    )
    goal = " ".join(f"(catalogued {b}) (on-shelf2 {b})" for b in every)
    return (
        f"(define (problem library-{n_books}x{carts})\n"
        "  (:domain library)\n"
        f"  (:objects {' '.join(every)} - book {' '.join(loads)} - load)\n"
        "  (:init (robot-at cart) (handempty) (holder-free) "
        f"(cart-present load1) {order} {init})\n"
        f"  (:goal (and {goal})))\n"
    )


if __name__ == "__main__":  # pragma: no cover
    import sys

    args = [int(a) for a in sys.argv[1:3]]
    print(library_problem(*(args or [20])), end="")
