# strux::detection — see docs/architecture.md
