"""``dfc live``: an architecture running in this process, watched and steered from a browser page.

* ``runner.LiveRun``: the simulation thread (run, pause, step, reset, speed, a new parameter value);
* ``frames``: what is drawn, and a frame as a binary message (1-D float32, 2-D uint8);
* ``tuning``: the parameters offered as sliders, and how a new value reaches the running step;
* ``server``: the aiohttp server, the page's data and its websocket; ``static/``: the page.
"""
