"""The shipped environments, each one package written as a user's env is (``nav``,
``humanoid``, ``metaworld``), found through the ``seqreward.envs`` entry points."""
