"""torch.nn baseline for encoder_layer_vs_torch.sh: the same TransformerEncoderLayer step."""
import sys
import time

import torch

batch, tokens, d, heads, ffn, steps = (int(a) for a in sys.argv[1:7])
torch.set_num_threads(1)
layer = torch.nn.TransformerEncoderLayer(d, heads, ffn, dropout=0.0, activation="gelu",
                                         batch_first=True)
x = torch.rand(batch, tokens, d, requires_grad=True)
mask = torch.zeros(batch, tokens, dtype=torch.bool)
mask[:, tokens * 85 // 100:] = True
dy = torch.full((batch, tokens, d), 0.01)
elapsed = 0.0
for step in range(steps + 1):  # step 0 warms up
    start = time.process_time()
    y = layer(x, src_key_padding_mask=mask)
    layer.zero_grad()
    y.backward(dy)
    if step > 0:
        elapsed += time.process_time() - start
print(f"ms_per_step={1e3 * elapsed / steps:.2f}")
