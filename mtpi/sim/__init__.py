"""mtpi.sim: the robosuite tasks, cameras, hand, demonstrators and episode outcomes."""

from mtpi.sim import quiet

quiet.install()  # before any mtpi.sim module imports robosuite
