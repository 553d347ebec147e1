# simulator: see sim/README.md
