"""Sentences into CDs: the verb lexicon and the reader."""
