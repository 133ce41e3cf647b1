# strux::semantics — see docs/architecture.md
