"""Generate the library scenario's PDDL problem for any number of books."""

from __future__ import annotations


def library_problem(n_books: int) -> str:
    """Return the PDDL problem text for ``n_books`` books on the cart's first shelf.

    Args:
        n_books: number of books, at least 1.

    Raises:
        ValueError: if ``n_books`` < 1.

    >>> "book3" in library_problem(3) and "book4" not in library_problem(3)
    True
    """
    if n_books < 1:
        raise ValueError(f"the library needs at least 1 book, got {n_books}")
    books = [f"book{i}" for i in range(1, n_books + 1)]
    init = " ".join(f"(on-shelf1 {b}) (closed {b})" for b in books)
    goal = " ".join(f"(catalogued {b}) (on-shelf2 {b})" for b in books)
    return (
        f"(define (problem library-{n_books})\n"
        "  (:domain library)\n"
        f"  (:objects {' '.join(books)} - book)\n"
        f"  (:init (robot-at cart) (handempty) (holder-free) {init})\n"
        f"  (:goal (and {goal})))\n"
    )


if __name__ == "__main__":  # pragma: no cover
    import sys

    print(library_problem(int(sys.argv[1]) if len(sys.argv) > 1 else 20), end="")
