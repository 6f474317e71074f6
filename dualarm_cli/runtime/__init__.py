"""Runtime helpers under every layer: run folders and files, the result cache, worker
processes, the MuJoCo import, the machine a run ran on (no robotics here)."""
