# Host board: wiring added with the runtime (issue 4).
