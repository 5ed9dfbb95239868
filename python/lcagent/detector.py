"""The VLM (a CLIP-style dual encoder): camera views and captions embedded and scored."""

import numpy as np

from lcagent import _lcagent


class Detector:
    """Scores camera views against captions. Detector() loads the embedded model
    (assets/models/vlm); Detector(dir) a model directory (`lcagent vlm-train --out`) or a shipped
    model by name ("embedded", "holders": the one that reads hands and grippers it never saw).

    Images are uint8 [B, views, S, S, 3] (the views side by side as the env's cameras give them),
    or an env observation (a dict with the two views), which counts as a batch of one."""

    def __init__(self, dir=""):
        self._d = _lcagent.Detector(str(dir))

    @property
    def gamma(self):
        """The threshold above which a score counts as a detection."""
        return self._d.gamma

    @property
    def embed_dim(self):
        return self._d.embed_dim

    def _images(self, images):
        if isinstance(images, dict):
            views = [k for k in images if k != "state"]
            if len(views) != self._d.views:
                raise ValueError(f"an observation with {self._d.views} camera views is needed, this one has "
                                 f"{views or 'none'} (create the env with cameras=True)")
            return np.stack([images[k] for k in views])[None]
        return images

    @staticmethod
    def _texts(texts):
        if isinstance(texts, str):
            texts = [texts]
        texts = list(texts)
        if not all(isinstance(t, str) for t in texts):
            raise TypeError("captions must be strings")
        return texts

    def embed_images(self, images):
        """L2-normalised image embeddings, float32 [B, embed_dim]."""
        return self._d.embed_images(self._images(images))

    def embed_texts(self, texts):
        """L2-normalised caption embeddings, float32 [T, embed_dim]."""
        return self._d.embed_texts(self._texts(texts))

    def scores(self, images, texts):
        """Cosine similarities, float32 [B, T]."""
        return self._d.scores(self._images(images), self._texts(texts))

    def detect(self, images, texts, gamma=None):
        """bool [B, T]: scores above gamma (the model's own when None)."""
        return self.scores(images, texts) > (self.gamma if gamma is None else gamma)
