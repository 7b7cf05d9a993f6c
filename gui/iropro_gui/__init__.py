"""The Viser web GUI of iropro-baxter (built in a later issue).

Lives in ``gui/iropro_gui`` so that no top-level package named ``gui`` is ever installed.
"""
