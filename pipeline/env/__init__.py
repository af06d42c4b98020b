"""The Go2 terrain task: batched simulation, observations, rewards, curriculum, SB3 and gymnasium APIs.

Importing this package registers the single-robot task with gymnasium as `quadrl/Go2Terrain-v0`:
`gymnasium.make("quadrl/Go2Terrain-v0", terrain_dir="data/terrain")`.
"""

import gymnasium

ENV_ID = "quadrl/Go2Terrain-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(ENV_ID, entry_point="pipeline.env.gym_env:Go2TerrainEnv")
