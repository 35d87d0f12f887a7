"""Speech in and out: pocketsphinx recognition, audio files, espeak-ng."""
