"""Running trained policies on pinned terrain levels, summarizing what they did, and comparing the student
with the teacher."""
