#!/usr/bin/python3
"""PyTorch reference of the UniPlanner network (GameFormer-Planner + GFTM + S2D + HFTDN).

Built only from torch.nn modules (nn.LSTM, nn.GRU, nn.MultiheadAttention, nn.TransformerEncoder,
...), with the module tree of MCZhi/GameFormer-Planner so that state_dict names match the C++ model
(core/model/) one to one. Spec: ../shared/reference/gameformer.md §2-4, ref/uniplanner.md §3-8.

Two uses:
  golden  python3 uniplanner_reference.py golden --phase {gftm,main,hftdn} --out FILE
          writes one safetensors file with the tiny-config inputs ("input.*"), every parameter
          ("param.*"), the forward outputs and loss terms ("output.*") and every parameter
          gradient of the phase ("grad.*"), computed in float64 from the float32 weights and
          inputs; the C++ parity test loads it.
  load    python3 uniplanner_reference.py load --weights FILE
          loads a (C++-exported) safetensors state dict into the tiny reference, strict.
  bench   python3 uniplanner_reference.py bench --config paper --batch 32 --steps 3 --threads 1
          times phase-II training steps (forward + loss + backward, dropout on) after one warm-up
          step; prints cpu_samples_per_s (process CPU time) and samples_per_s=<x> (wall) last.

Dimensions: B batch, A actors (1 + neighbours encoded), N decoded agents (1 + neighbours
predicted), M modes, H history frames, F future steps, d hidden size.
"""
import argparse
import math
import os
import resource
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


# ------------------------------------------------------------------------------------------------
# Configurations (the C++ presets in core/model/uniplanner_config.h carry the same numbers)
# ------------------------------------------------------------------------------------------------
PAPER = dict(d=256, heads=8, ffn=1024, encoder_layers=3, decoder_levels=0, neighbors=20,
             predicted_neighbors=10, modes=6, history=21, future=80, lanes=40, lane_points=50,
             crosswalks=5, crosswalk_points=30, route_lanes=10, route_points=50, segment=10,
             candidates=9, groups=3, dropout=0.1, s2d_threshold=0.7,
             use_gftm=True, use_s2d=True, use_hftdn=True)

TINY = dict(d=8, heads=2, ffn=16, encoder_layers=2, decoder_levels=1, neighbors=3,
            predicted_neighbors=2, modes=3, history=6, future=8, lanes=3, lane_points=20,
            crosswalks=2, crosswalk_points=10, route_lanes=2, route_points=20, segment=10,
            candidates=6, groups=2, dropout=0.0, s2d_threshold=0.5,
            use_gftm=True, use_s2d=True, use_hftdn=True)

DT = 0.1


# ------------------------------------------------------------------------------------------------
# Building blocks (GameFormer/predictor_modules.py)
# ------------------------------------------------------------------------------------------------
class PositionalEncoding(nn.Module):
    """pe[p, 2i] = sin(p / 10000^(2i/d)), pe[p, 2i+1] = cos(...), added over the point axis."""

    def __init__(self, d, max_len, dropout):
        super().__init__()
        position = torch.arange(max_len).unsqueeze(1)
        div_term = torch.exp(torch.arange(0, d, 2) * (-math.log(10000.0) / d))
        pe = torch.zeros(1, max_len, d)
        pe[0, :, 0::2] = torch.sin(position * div_term)
        pe[0, :, 1::2] = torch.cos(position * div_term)
        self.register_buffer('pe', pe, persistent=False)
        self.dropout = nn.Dropout(dropout)

    def forward(self, x):  # (B, E, P, d)
        return self.dropout(x + self.pe)


class AgentEncoder(nn.Module):
    def __init__(self, agent_dim, d):
        super().__init__()
        self.motion = nn.LSTM(agent_dim, d, 2, batch_first=True)

    def forward(self, x):  # (B, H, D) -> (B, d): last step of the top layer
        traj, _ = self.motion(x)
        return traj[:, -1]


class VectorMapEncoder(nn.Module):
    def __init__(self, map_dim, map_len, cfg):
        super().__init__()
        d = cfg['d']
        self.segment = cfg['segment']
        self.point_net = nn.Sequential(nn.Linear(map_dim, d // 4), nn.ReLU(),
                                       nn.Linear(d // 4, d // 2), nn.ReLU(),
                                       nn.Linear(d // 2, d))
        self.position_encode = PositionalEncoding(d, map_len, cfg['dropout'])

    def forward(self, polylines):  # (B, E, P, D) -> tokens (B, E*P/S, d), mask (B, E*P/S)
        B, E, P, _ = polylines.shape
        S = self.segment
        encoding = self.position_encode(self.point_net(polylines))
        tokens = encoding.reshape(B, E, P // S, S, -1).max(dim=3).values.reshape(B, E * P // S, -1)
        mask = torch.eq(polylines[..., 0], 0).reshape(B, E, P // S, S).max(dim=-1).values
        return tokens, mask.reshape(B, -1)


def feed_forward(cfg):
    return nn.Sequential(nn.Linear(cfg['d'], cfg['ffn']), nn.GELU(), nn.Dropout(cfg['dropout']),
                         nn.Linear(cfg['ffn'], cfg['d']), nn.Dropout(cfg['dropout']))


class SelfTransformer(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.self_attention = nn.MultiheadAttention(cfg['d'], cfg['heads'], cfg['dropout'],
                                                    batch_first=True)
        self.norm_1 = nn.LayerNorm(cfg['d'])
        self.norm_2 = nn.LayerNorm(cfg['d'])
        self.ffn = feed_forward(cfg)

    def forward(self, x, mask):
        attention, _ = self.self_attention(x, x, x, key_padding_mask=mask)
        h = self.norm_1(attention + x)
        return self.norm_2(self.ffn(h) + h)


class CrossTransformer(nn.Module):
    """No residual around the cross-attention (GameFormer quirk 1)."""

    def __init__(self, cfg):
        super().__init__()
        self.cross_attention = nn.MultiheadAttention(cfg['d'], cfg['heads'], cfg['dropout'],
                                                     batch_first=True)
        self.transformer = feed_forward(cfg)
        self.norm_1 = nn.LayerNorm(cfg['d'])
        self.norm_2 = nn.LayerNorm(cfg['d'])

    def forward(self, query, key, value, mask):
        attention, _ = self.cross_attention(query, key, value, key_padding_mask=mask)
        h = self.norm_1(attention)
        return self.norm_2(self.transformer(h) + h)


class GMMPredictor(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        d = cfg['d']
        self.future = cfg['future']
        self.gaussian = nn.Sequential(nn.Linear(d, 2 * d), nn.ELU(), nn.Dropout(cfg['dropout']),
                                      nn.Linear(2 * d, self.future * 4))
        self.score = nn.Sequential(nn.Linear(d, d // 4), nn.ELU(), nn.Linear(d // 4, 1))

    def forward(self, x):  # (B, N, M, d) -> (B, N, M, F, 4), (B, N, M)
        B, N, M, _ = x.shape
        return self.gaussian(x).view(B, N, M, self.future, 4), self.score(x).squeeze(-1)


class FutureEncoder(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        d = cfg['d']
        self.mlp = nn.Sequential(nn.Linear(5, d // 4), nn.ReLU(), nn.Linear(d // 4, d))

    def forward(self, trajs, current_states):  # (B, N, M, F, 2), (B, N, 5) -> (B, N, M, d)
        M = trajs.shape[2]
        current = current_states.unsqueeze(2).expand(-1, -1, M, -1)
        xy = torch.cat([current[:, :, :, None, :2], trajs], dim=-2)
        dxy = torch.diff(xy, dim=-2)
        v = dxy / DT
        theta = torch.atan2(dxy[..., 1], dxy[..., 0].clamp(min=1e-6)).unsqueeze(-1)
        features = torch.cat([trajs, theta, v], dim=-1)
        return self.mlp(features.detach()).max(dim=-2).values


# ------------------------------------------------------------------------------------------------
# GFTM and S2D (ref/uniplanner.md §3-4)
# ------------------------------------------------------------------------------------------------
class GFTM(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        d = cfg['d']
        self.lstm = nn.LSTM(5, d, 1, batch_first=True)
        self.gru = nn.GRU(5, d, 1, batch_first=True)
        self.fusion = nn.Linear(2 * d, d)

    def prior(self, history):  # (B, H-1, 5) -> (B, d)
        lstm_out, _ = self.lstm(history)
        gru_out, _ = self.gru(history)
        pooled = torch.cat([lstm_out.max(dim=1).values, gru_out.max(dim=1).values], dim=-1)
        return F.relu(self.fusion(pooled))


class S2D(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.threshold = cfg['s2d_threshold']
        self.theta = nn.Parameter(torch.zeros(cfg['d']))
        self.gate = nn.Linear(cfg['d'], cfg['d'])

    def forward(self, prior):  # (B, d) -> masked prior (B, d), mask (B, d)
        p = torch.sigmoid(self.gate(prior + self.theta))
        mask = (p > self.threshold).float()
        mask_st = mask + p - p.detach()
        return prior * mask_st, mask


def gftm_history(ego_past):
    """(B, H, 7) ego past -> (B, H-1, 5) [x, y, ψ, v, ω] from rows 1..H-1 (ref/uniplanner.md §1)."""
    rows = ego_past[:, 1:]
    v = torch.hypot(rows[..., 3], rows[..., 4])
    dpsi = ego_past[:, 1:, 2] - ego_past[:, :-1, 2]
    omega = torch.atan2(torch.sin(dpsi), torch.cos(dpsi)) / DT
    return torch.stack([rows[..., 0], rows[..., 1], rows[..., 2], v, omega], dim=-1)


# ------------------------------------------------------------------------------------------------
# Encoder, decoder, planner (GameFormer/predictor.py) with the prior token and HFTDN
# ------------------------------------------------------------------------------------------------
class Encoder(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        d = cfg['d']
        self.agent_encoder = AgentEncoder(11, d)
        self.ego_encoder = AgentEncoder(7, d)
        self.lane_encoder = VectorMapEncoder(7, cfg['lane_points'], cfg)
        self.crosswalk_encoder = VectorMapEncoder(3, cfg['crosswalk_points'], cfg)
        layer = nn.TransformerEncoderLayer(d_model=d, nhead=cfg['heads'], dim_feedforward=cfg['ffn'],
                                           activation=F.gelu, dropout=cfg['dropout'],
                                           batch_first=True)
        self.fusion_encoder = nn.TransformerEncoder(layer, cfg['encoder_layers'],
                                                    enable_nested_tensor=False)
        if cfg['use_gftm']:
            self.prior_projection = nn.Linear(d, d)

    def forward(self, inputs, prior):
        ego, neighbors = inputs['ego_agent_past'], inputs['neighbor_agents_past']
        actors = torch.cat([ego[:, None, :, :5], neighbors[..., :5]], dim=1)
        encoded_actors = torch.stack([self.ego_encoder(ego)] +
                                     [self.agent_encoder(neighbors[:, i])
                                      for i in range(neighbors.shape[1])], dim=1)
        actors_mask = torch.eq(actors[:, :, -1].sum(-1), 0)
        lanes, lanes_mask = self.lane_encoder(inputs['lanes'])
        crosswalks, crosswalks_mask = self.crosswalk_encoder(inputs['crosswalks'])
        tokens = [encoded_actors, lanes, crosswalks]
        masks = [actors_mask, lanes_mask, crosswalks_mask]
        if prior is not None:
            tokens.append(self.prior_projection(prior)[:, None])
            masks.append(torch.zeros_like(actors_mask[:, :1]))
        mask = torch.cat(masks, dim=1)
        encoding = self.fusion_encoder(torch.cat(tokens, dim=1), src_key_padding_mask=mask)
        return actors, encoding, mask


def add_current_xy(trajs, current_states):
    """(B, N, M, F, 4) offsets + each agent's current xy (B, A, 5) on the mu columns."""
    offset = torch.zeros_like(trajs)
    offset[..., :2] = current_states[:, :trajs.shape[1], None, None, :2]
    return trajs + offset


class InitialPredictionDecoder(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.agents = cfg['predicted_neighbors'] + 1
        self.modes = cfg['modes']
        self.multi_modal_query_embedding = nn.Embedding(cfg['modes'], cfg['d'])
        self.agent_query_embedding = nn.Embedding(self.agents, cfg['d'])
        self.query_encoder = CrossTransformer(cfg)
        self.predictor = GMMPredictor(cfg)

    def forward(self, current_states, encoding, mask):
        N = self.agents
        query = (encoding[:, :N, None] + self.multi_modal_query_embedding.weight[None, :, :] +
                 self.agent_query_embedding.weight[:, None, :])
        content = torch.stack([self.query_encoder(query[:, i], encoding, encoding, mask)
                               for i in range(N)], dim=1)
        trajs, scores = self.predictor(content)
        return content, add_current_xy(trajs, current_states), scores


class InteractionDecoder(nn.Module):
    def __init__(self, cfg, future_encoder):
        super().__init__()
        self.interaction_encoder = SelfTransformer(cfg)
        self.query_encoder = CrossTransformer(cfg)
        self.future_encoder = future_encoder
        self.decoder = GMMPredictor(cfg)

    def forward(self, current_states, last_trajs, last_scores, last_content, encoding, mask):
        N = last_trajs.shape[1]
        multi_futures = self.future_encoder(last_trajs[..., :2], current_states[:, :N])
        futures = (multi_futures * last_scores.softmax(-1).unsqueeze(-1)).mean(dim=2)
        interaction = self.interaction_encoder(futures, mask[:, :N])
        encoding = torch.cat([interaction, encoding], dim=1)
        mask = torch.cat([mask[:, :N], mask], dim=1).unsqueeze(1).expand(-1, N, -1).clone()
        for i in range(N):
            mask[:, i, i] = True
        query = last_content + multi_futures
        content = torch.stack([self.query_encoder(query[:, i], encoding, encoding, mask[:, i])
                               for i in range(N)], dim=1)
        trajs, scores = self.decoder(content)
        return content, add_current_xy(trajs, current_states), scores


class Decoder(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.initial_predictor = InitialPredictionDecoder(cfg)
        future_encoder = FutureEncoder(cfg)
        self.interaction_stage = nn.ModuleList([InteractionDecoder(cfg, future_encoder)
                                                for _ in range(cfg['decoder_levels'])])

    def forward(self, actors, encoding, mask):
        current_states = actors[:, :, -1]
        content, trajs, scores = self.initial_predictor(current_states, encoding, mask)
        levels = [(trajs, scores)]
        for stage in self.interaction_stage:
            content, trajs, scores = stage(current_states, trajs, scores, content, encoding, mask)
            levels.append((trajs, scores))
        return levels, content[:, 0]


class HFTDNGuide(nn.Module):
    """UDTGM (shared LSTM over candidate futures, mean per group, max over groups) -> Q;
    cross-attention of Q over the ego's mode contents -> R; zero-initialised injection."""

    def __init__(self, cfg):
        super().__init__()
        d = cfg['d']
        self.groups = cfg['groups']
        self.udtgm = nn.LSTM(3, d, 1, batch_first=True)
        self.cross_attention = nn.MultiheadAttention(d, cfg['heads'], 0.0, batch_first=True)
        self.injection = nn.Linear(d, 2 * d)
        nn.init.zeros_(self.injection.weight)
        nn.init.zeros_(self.injection.bias)

    def forward(self, candidates, env_encoding):  # (B, K, F, 3), (B, M, d) -> (B, 2d)
        B, K, T, _ = candidates.shape
        _, (h, _) = self.udtgm(candidates.reshape(B * K, T, 3))
        encoded = h[-1].reshape(B, self.groups, K // self.groups, -1)
        query = encoded.mean(dim=2).max(dim=1).values[:, None]
        guide, _ = self.cross_attention(query, env_encoding, env_encoding)
        return self.injection(guide[:, 0])


class NeuralPlanner(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        d = cfg['d']
        self.future = cfg['future']
        self.route_encoder = VectorMapEncoder(3, cfg['route_points'], cfg)
        self.route_fusion = CrossTransformer(cfg)
        self.plan_decoder = nn.Sequential(nn.Linear(2 * d, d), nn.ELU(), nn.Dropout(cfg['dropout']),
                                          nn.Linear(d, self.future * 2))

    @staticmethod
    def dynamics_layer(controls, initial_state):  # (B, F, 2), (B, 5) -> (B, F, 3)
        max_a, max_d = 5.0, 0.5
        vel_init = torch.hypot(initial_state[..., 3], initial_state[..., 4])
        vel = vel_init[:, None] + torch.cumsum(controls[..., 0].clamp(-max_a, max_a) * DT, dim=-1)
        vel = torch.clamp(vel, min=0)
        yaw_rate = controls[..., 1].clamp(-max_d, max_d) * vel
        yaw = initial_state[:, None, 2] + torch.cumsum(yaw_rate * DT, dim=-1)
        yaw = torch.fmod(yaw, 2 * torch.pi)
        x = initial_state[:, None, 0] + torch.cumsum(vel * torch.cos(yaw) * DT, dim=-1)
        y = initial_state[:, None, 1] + torch.cumsum(vel * torch.sin(yaw) * DT, dim=-1)
        return torch.stack((x, y, yaw), dim=-1)

    def forward(self, env_encoding, route_lanes, initial_state, guide=None):
        route_tokens, mask = self.route_encoder(route_lanes)
        mask = mask.clone()
        mask[:, 0] = False
        route_encoding = self.route_fusion(env_encoding, route_tokens, route_tokens, mask)
        pooled = torch.cat([env_encoding, route_encoding], dim=-1).max(dim=1).values
        if guide is not None:
            pooled = pooled + guide
        control = self.plan_decoder(pooled).reshape(-1, self.future, 2)
        return self.dynamics_layer(control, initial_state)


class UniPlanner(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.cfg = cfg
        if cfg['use_gftm']:
            self.gftm = GFTM(cfg)
            d = cfg['d']  # the phase-I pre-training head (core/model/gftm.h names it gftm_head)
            self.gftm_head = nn.Sequential(nn.Linear(d, 2 * d), nn.ReLU(), nn.Linear(2 * d, cfg['future'] * 3))
            if cfg['use_s2d']:
                self.s2d = S2D(cfg)
        self.encoder = Encoder(cfg)
        self.decoder = Decoder(cfg)
        self.planner = NeuralPlanner(cfg)
        if cfg['use_hftdn']:
            self.hftdn = HFTDNGuide(cfg)

    def forward(self, inputs, phase):
        """phase 'main' (S2D mask on), 'hftdn' or 'inference' (mask off, HFTDN on)."""
        out = {}
        prior = None
        if self.cfg['use_gftm']:
            with torch.no_grad():
                prior = self.gftm.prior(gftm_history(inputs['ego_agent_past']))
            if self.cfg['use_s2d'] and phase == 'main':
                prior, mask = self.s2d(prior)
                out['s2d_mask'] = mask
        actors, encoding, mask = self.encoder(inputs, prior)
        levels, env_encoding = self.decoder(actors, encoding, mask)
        guide = None
        if self.cfg['use_hftdn'] and phase != 'main':
            guide = self.hftdn(inputs['candidates'], env_encoding)
        out['plan'] = self.planner(env_encoding, inputs['route_lanes'], actors[:, 0, -1], guide)
        for k, (trajs, scores) in enumerate(levels):
            out[f'level_{k}_interactions'] = trajs
            out[f'level_{k}_scores'] = scores
        out['levels'] = levels
        return out


# ------------------------------------------------------------------------------------------------
# Losses (GameFormer/train_utils.py; ref/uniplanner.md §3, §5, §7) and open-loop metrics (§4)
# ------------------------------------------------------------------------------------------------
def imitation_loss(gmm, scores, gt):
    """gmm (B,N,M,F,4), scores (B,N,M), gt (B,N,F,3) -> gmm NLL, score CE, best_mode_mu (B,N,F,2)."""
    distance = torch.norm(gmm[..., :2] - gt[:, :, None, :, :2], dim=-1)
    best_mode = torch.argmin(distance.mean(-1), dim=-1)
    B, N = gmm.shape[:2]
    best = gmm[torch.arange(B)[:, None], torch.arange(N)[None, :], best_mode]  # (B, N, F, 4)
    dx = gt[..., 0] - best[..., 0]
    dy = gt[..., 1] - best[..., 1]
    log_std_x = torch.clamp(best[..., 2], -2, 2)
    log_std_y = torch.clamp(best[..., 3], -2, 2)
    nll = log_std_x + log_std_y + 0.5 * (torch.square(dx / torch.exp(log_std_x)) +
                                         torch.square(dy / torch.exp(log_std_y)))
    score_ce = F.cross_entropy(scores.permute(0, 2, 1), best_mode, label_smoothing=0.2,
                               reduction='none')
    score_ce = (score_ce * torch.ne(gt[:, :, 0, 0], 0)).mean()
    return nll.mean(), score_ce, best[..., :2]


def prediction_loss(levels, ego_future, neighbors_future):
    gt = torch.cat([ego_future[:, None], neighbors_future], dim=1)
    valid = torch.ne(neighbors_future[..., 0], 0)  # (B, N-1, F)
    total_nll, total_ce, best_mu = 0.0, 0.0, None
    for trajs, scores in levels:
        masked = torch.cat([trajs[:, :1], trajs[:, 1:] * valid[:, :, None, :, None]], dim=1)
        nll, ce, best_mu = imitation_loss(masked, scores, gt)
        total_nll, total_ce = total_nll + nll, total_ce + ce
    return total_nll, total_ce, best_mu


def planning_loss(plan, ego_future):
    return F.smooth_l1_loss(plan, ego_future) + F.smooth_l1_loss(plan[:, -1], ego_future[:, -1])


def gftm_loss(pred, future):
    return F.smooth_l1_loss(pred[..., :2], future[..., :2]) + F.smooth_l1_loss(pred[..., 2], future[..., 2])


def open_loop_metrics(plan, best_mu, ego_future, neighbors_future):
    valid = torch.ne(neighbors_future[..., :2], 0)
    plan_distance = torch.norm(plan[..., :2] - ego_future[..., :2], dim=-1)
    diff = plan[..., 2] - ego_future[..., 2]
    heading_error = torch.abs(torch.atan2(torch.sin(diff), torch.cos(diff)))
    pred_distance = torch.norm(best_mu[:, 1:] * valid - neighbors_future[..., :2], dim=-1)
    agent_valid = valid[:, :, 0, 0]
    return {'planner_ade': plan_distance.mean(), 'planner_fde': plan_distance[:, -1].mean(),
            'planner_ahe': heading_error.mean(), 'planner_fhe': heading_error[:, -1].mean(),
            'predictor_ade': pred_distance.mean(-1)[agent_valid].mean(),
            'predictor_fde': pred_distance[..., -1][agent_valid].mean()}


# ------------------------------------------------------------------------------------------------
# Deterministic inputs (tiny scenes with padded slots, so every mask path is exercised)
# ------------------------------------------------------------------------------------------------
def make_inputs(cfg, batch, generator):
    def rand(*shape, scale=1.0):
        return (torch.rand(*shape, generator=generator) * 2 - 1) * scale

    H, T, A1 = cfg['history'], cfg['future'], cfg['neighbors']
    ego = rand(batch, H, 7, scale=2.0)
    ego[:, -1, :3] = 0.0  # ego pose at t0 is the origin
    ego[:, -1, 3] = 3.0 + rand(batch, scale=1.0)
    neighbors = rand(batch, A1, H, 11, scale=5.0)
    neighbors[:, -1] = 0.0  # the last neighbour slot is empty (masked actor)
    lanes = rand(batch, cfg['lanes'], cfg['lane_points'], 7, scale=20.0)
    lanes[:, -1] = 0.0  # one padded lane
    crosswalks = rand(batch, cfg['crosswalks'], cfg['crosswalk_points'], 3, scale=20.0)
    crosswalks[:, -1, cfg['segment']:] = 0.0  # a partly padded crosswalk
    route = rand(batch, cfg['route_lanes'], cfg['route_points'], 3, scale=20.0)
    route[:, -1] = 0.0
    ego_future = rand(batch, T, 3, scale=3.0)
    neighbors_future = rand(batch, A1, T, 3, scale=5.0)  # all encoded neighbours, as a SceneBatch
    neighbors_future[:, cfg['predicted_neighbors'] - 1] = 0.0  # an invalid predicted neighbour
    neighbors_future[0, 0, T // 2:] = 0.0  # partly invalid neighbour
    candidates = rand(batch, cfg['candidates'], T, 3, scale=0.5)  # small: the tiny LSTM stays unsaturated
    return {'ego_agent_past': ego, 'neighbor_agents_past': neighbors, 'lanes': lanes,
            'crosswalks': crosswalks, 'route_lanes': route, 'ego_agent_future': ego_future,
            'neighbor_agents_future': neighbors_future, 'candidates': candidates}


def phase_losses(model, inputs, phase):
    out = model(inputs, phase)
    neighbors_future = inputs['neighbor_agents_future'][:, :model.cfg['predicted_neighbors']]
    nll, ce, best_mu = prediction_loss(out['levels'], inputs['ego_agent_future'], neighbors_future)
    plan_loss = planning_loss(out['plan'], inputs['ego_agent_future'])
    out['loss_plan'], out['loss_gmm'], out['loss_score'] = plan_loss, nll, ce
    out['loss'] = plan_loss + nll + ce if phase == 'main' else plan_loss
    out.update(open_loop_metrics(out['plan'], best_mu, inputs['ego_agent_future'], neighbors_future))
    return out


def set_trainable(model, phase):
    for name, p in model.named_parameters():
        top = name.split('.')[0]
        if phase == 'gftm':
            p.requires_grad_(top in ('gftm', 'gftm_head'))
        elif phase == 'main':
            p.requires_grad_(top not in ('gftm', 'gftm_head', 'hftdn'))
        else:
            p.requires_grad_(top == 'hftdn')


# ------------------------------------------------------------------------------------------------
# Commands
# ------------------------------------------------------------------------------------------------
def golden(args):
    import safetensors_io
    torch.manual_seed(args.seed)
    cfg = dict(TINY)
    model = UniPlanner(cfg)
    if args.phase == 'hftdn':
        # A trained-looking state, so HFTDN's gradients are not vanishingly small: a non-zero
        # injection, and sharper decoder attention so that the ego's mode contents (HFTDN's keys)
        # differ between modes (at initialisation they are nearly equal).
        with torch.no_grad():
            model.hftdn.injection.weight.uniform_(-0.3, 0.3)
            model.hftdn.injection.bias.uniform_(-0.3, 0.3)
            for stage in [model.decoder.initial_predictor, *model.decoder.interaction_stage]:
                stage.query_encoder.cross_attention.in_proj_weight.mul_(6.0)
    with torch.no_grad():  # a non-zero θ so S2D's θ path is exercised
        model.s2d.theta.uniform_(-0.5, 0.5)
    generator = torch.Generator().manual_seed(args.seed + 1)
    inputs = make_inputs(cfg, args.batch, generator)
    tensors = {f'input.{k}': v for k, v in inputs.items()}
    tensors.update({f'param.{k}': v.detach().clone() for k, v in model.state_dict().items()})
    # The float32 weights and inputs are run in float64, so the golden is the exact answer rounded
    # once to float32 and a parity error measures the C++ float32 arithmetic alone.
    model.double()
    inputs = {k: v.double() for k, v in inputs.items()}
    set_trainable(model, args.phase)
    if args.phase == 'gftm':
        history = inputs['ego_agent_past'][:, 1:, :5].clone()  # any (B, H-1, 5) history will do
        tensors['input.history'] = history
        pred = model.gftm_head(model.gftm.prior(history)).view(history.shape[0], -1, 3)
        loss = gftm_loss(pred, inputs['ego_agent_future'])
        outputs = {'prediction': pred, 'loss': loss}
    else:
        outputs = phase_losses(model, inputs, args.phase)
        outputs.pop('levels')
        loss = outputs['loss']
    loss.backward()
    for k, v in outputs.items():
        tensors[f'output.{k}'] = v.detach().float().reshape(v.shape if v.dim() else (1,))
    for name, p in model.named_parameters():
        if p.requires_grad:
            tensors[f'grad.{name}'] = p.grad.detach().clone()
    safetensors_io.save(args.out, {k: v.numpy().astype(np.float32) for k, v in tensors.items()},
                        metadata={'phase': args.phase, 'seed': args.seed})
    print(f'wrote {len(tensors)} tensors to {args.out}; loss={loss.item():.6f}')


def load(args):
    """Loads a safetensors state dict (e.g. exported by the C++ model) into the tiny reference
    with strict=True, so every name and shape must match a PyTorch module's."""
    import safetensors_io
    tensors, _ = safetensors_io.load(args.weights)
    model = UniPlanner(dict(TINY))
    model.load_state_dict({k: torch.from_numpy(v) for k, v in tensors.items()}, strict=True)
    print(f'loaded {len(tensors)} tensors into the PyTorch reference (strict)')


def bench(args):
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    cfg = dict(PAPER if args.config == 'paper' else TINY)
    model = UniPlanner(cfg)
    model.train()
    set_trainable(model, 'main')
    generator = torch.Generator().manual_seed(1)
    inputs = make_inputs(cfg, args.batch, generator)
    n_params = sum(p.numel() for p in model.parameters())

    optimizer = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad])

    def step():
        model.zero_grad(set_to_none=False)
        phase_losses(model, inputs, 'main')['loss'].backward()
        optimizer.step()

    step()  # warm-up
    start, cpu_start = time.perf_counter(), time.process_time()
    for _ in range(args.steps):
        step()
    elapsed = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f'parameters={n_params}')
    print(f'peak_rss_mb={peak_mb:.1f}')
    print(f'seconds_per_step={elapsed / args.steps:.4f} cpu_seconds_per_step={cpu / args.steps:.4f}')
    print(f'cpu_samples_per_s={args.batch * args.steps / cpu:.3f}')
    print(f'samples_per_s={args.batch * args.steps / elapsed:.3f}')


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)
    g = sub.add_parser('golden')
    g.add_argument('--phase', choices=['gftm', 'main', 'hftdn'], required=True)
    g.add_argument('--out', required=True)
    g.add_argument('--batch', type=int, default=2)
    g.add_argument('--seed', type=int, default=3407)
    w = sub.add_parser('load')
    w.add_argument('--weights', required=True)
    b = sub.add_parser('bench')
    b.add_argument('--config', choices=['paper', 'tiny'], default='paper')
    b.add_argument('--batch', type=int, default=32)
    b.add_argument('--steps', type=int, default=3)
    b.add_argument('--threads', type=int, default=1)
    args = parser.parse_args()
    {'golden': golden, 'load': load, 'bench': bench}[args.command](args)


if __name__ == '__main__':
    main()
