"""The proprioceptive student: its input spec, teacher rollouts, history windows, the network, behaviour cloning
and DAgger, PPO fine-tuning, export."""
