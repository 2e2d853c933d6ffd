"""Plan formats: text tree, seed-paper Lisp, DOT, JSON, read and written without recursion."""
