"""The live window: the window and its loop, program reload, the file watcher and the --events stream."""
