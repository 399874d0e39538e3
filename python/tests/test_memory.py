"""1000 runs in one interpreter do not grow its memory by more than a few MB."""
import gibbsflock


def rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS in /proc/self/status")


def test_a_thousand_runs_keep_the_memory(short_scene):
    scene_file = short_scene(duration=0.25)
    def some_runs(n):
        for _ in range(n):
            result = gibbsflock.run(gibbsflock.load_scene(scene_file, overrides={"time.duration": 0.25}))
            assert result.trajectory["p"].shape == (6, 5, 3)
            assert result.metrics["steps"] == 5
    some_runs(50)  # warm-up: the registry, allocator pools, numpy's caches
    before = rss_kib()
    some_runs(1000)
    grown = rss_kib() - before
    assert grown < 4 * 1024, f"1000 runs grew the resident memory by {grown} KiB"


def test_a_thousand_simulations_keep_the_memory(short_scene):
    scene = gibbsflock.load_scene(short_scene(duration=0.25))
    def some_simulations(n):
        for _ in range(n):
            sim = gibbsflock.Simulation(scene)
            sim.observation(0)
            sim.step(5)
            assert sim.state()[0].shape == (5, 3)
            assert sim.metrics()["steps"] == 5
    some_simulations(50)
    before = rss_kib()
    some_simulations(1000)
    grown = rss_kib() - before
    assert grown < 4 * 1024, f"1000 simulations grew the resident memory by {grown} KiB"
