"""One package per thesis chapter: its experiment config, the thesis's reference numbers and one script per table or figure."""
