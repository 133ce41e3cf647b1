# strux::pipeline — see docs/architecture.md
