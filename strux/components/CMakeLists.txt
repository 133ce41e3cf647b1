# strux::components — see docs/architecture.md
