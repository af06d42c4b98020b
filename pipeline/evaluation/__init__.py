"""Running trained policies on pinned terrain levels and summarizing what they did."""
