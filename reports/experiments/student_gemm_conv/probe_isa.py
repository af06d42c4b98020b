"""Train a TCN like the student's for a few Adam steps; print a hash of the weights."""
import hashlib, sys, time
import torch
from torch import nn
import torch.nn.functional as F

impl, threads = sys.argv[1], int(sys.argv[2])
torch.set_num_threads(threads)
torch.manual_seed(0)

class MatmulConv1d(nn.Conv1d):
    def forward(self, x):  # (B, C, L)
        k, s = self.kernel_size[0], self.stride[0]
        patches = x.unfold(2, k, s)  # (B, C, Lout, K)
        B, C, L, K = patches.shape
        cols = patches.permute(0, 2, 1, 3).reshape(B * L, C * K)
        out = torch.addmm(self.bias, cols, self.weight.reshape(self.out_channels, -1).t())
        return out.reshape(B, L, self.out_channels).transpose(1, 2)

Conv = nn.Conv1d if impl == "conv" else MatmulConv1d
P, H, C = 45, 50, 64
net = nn.Sequential(Conv(P, C, 5, 1), nn.ELU(), Conv(C, C, 5, 2), nn.ELU(), Conv(C, C, 5, 2), nn.ELU(),
                    nn.Flatten(), nn.Linear(C * 9, 64), nn.ELU(), nn.Linear(64, 12))
opt = torch.optim.Adam(net.parameters(), 1e-3)
g = torch.Generator().manual_seed(1)
x = torch.randn(4096, P, H, generator=g); y = torch.randn(4096, 12, generator=g)
start = time.perf_counter()
for epoch in range(3):
    for i in range(0, 4096, 512):
        loss = F.mse_loss(net(x[i:i+512]), y[i:i+512])
        opt.zero_grad(); loss.backward(); opt.step()
t = time.perf_counter() - start
h = hashlib.sha256(b"".join(p.detach().numpy().tobytes() for p in net.parameters())).hexdigest()[:12]
print(f"{impl} threads={threads} hash={h} s={t:.2f}")
