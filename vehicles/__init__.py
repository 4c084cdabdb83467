"""The built-in vehicle library: one builder script per vehicle family, installed as
``railmbs.vehicles``. ``railmbs vehicles`` lists them; ``railmbs critical cooperrider:truck``
builds one by its library name (``FILE.py:NAME`` loads any other script)."""
