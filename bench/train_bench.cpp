// Training-step throughput of partasm's C++ trainer pieces (model/train/nn.h), on the same
// synthetic batch as bench/train_throughput.py (its Python PyTorch twin). scripts/bench-train.sh
// runs both.
//
// Usage: train_bench --threads 2 --batch 8 --parts 10 --points 256 --layers 6 --d-model 256
//                    --samples 5 --steps 5 --warmup 1
// Prints one JSON line: {"impl": "cpp", "shapes_per_s": ..., ...}.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "bench/bench_args.h"
#include "model/train/batch.h"
#include "model/train/losses.h"
#include "model/train/networks.h"

using namespace partasm::model;

int main(int argc, char** argv) {
    std::map<std::string, int> a = {{"threads", 2},    {"batch", 8},    {"parts", 10},
                                    {"points", 256},   {"layers", 6},   {"d-model", 256},
                                    {"heads", 8},      {"ff-dim", 512}, {"noise-dim", 64},
                                    {"max-parts", 20}, {"samples", 5},  {"shape-points", 0},
                                    {"steps", 5},      {"warmup", 1},   {"profile", 0}};
    if (!partasm::bench::parse_bench_args(argc, argv, a)) return 1;
    torch::set_num_threads(a["threads"]);
    torch::manual_seed(0);
    const ModelConfig c = partasm::bench::bench_model_config(a, a["max-parts"]);
    auto net = make_network(c);
    net->train();
    // Same AdamW as the trainer's (model/train/train.cpp) is arithmetic-equal to torch's; torch's
    // is used here.
    torch::optim::AdamW opt(net->parameters(),
                            torch::optim::AdamWOptions(1.5e-4).weight_decay(1e-4));

    // The batch of train_throughput.py's make_batch: parts 0,1 and 2,3 equivalent, half the shapes
    // with two padded slots.
    const std::int64_t B = a["batch"], P = a["parts"], n = a["points"], S = a["samples"];
    Batch b;
    b.points = torch::rand({B, P, n, 3}) - 0.5;
    b.poses = torch::cat(
        {torch::rand({B, P, 3}) - 0.5,
         torch::nn::functional::normalize(torch::randn({B, P, 4}),
                                          torch::nn::functional::NormalizeFuncOptions().dim(-1))},
        -1);
    b.equivalence = torch::arange(P, torch::kInt64).repeat({B, 1});
    b.equivalence.select(1, 1).fill_(0);
    b.equivalence.select(1, 3).fill_(2);
    b.mask = torch::ones({B, P}, torch::kBool);
    b.mask.slice(0, B / 2).slice(1, P - 2).fill_(false);
    b.equivalence.masked_fill_(b.mask.logical_not(), -1);
    b.slots = torch::arange(P, torch::kInt64).repeat({B, 1});
    b.contacts = torch::zeros({B, P, P, 4});
    const Batch rep = b.repeat(S);
    ObjectiveOptions o;
    o.shape_points = a["shape-points"];

    double total = 0.0, cpu_total = 0.0, last_loss = 0.0;
    for (int step = 0; step < a["warmup"] + a["steps"]; ++step) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();  // process CPU time, all threads
        const torch::Tensor noise = torch::randn({S * B, P, c.noise_dim});
        opt.zero_grad();
        auto lap = [&, t = std::chrono::steady_clock::now()](const char* what) mutable {
            if (!a["profile"]) return;
            const auto now = std::chrono::steady_clock::now();
            std::fprintf(stderr, "%s %.3f s  ", what,
                         std::chrono::duration<double>(now - t).count());
            t = now;
        };
        const auto layers = net->forward(make_input(b, c, noise, S));
        lap("forward");
        const torch::Tensor loss = min_of_n_objective(layers, rep, S, o).loss;
        lap("objective");
        loss.backward();
        lap("backward");
        if (a["profile"]) {
            // The objective's parts separately, without gradient.
            torch::NoGradGuard ng;
            lap("-");
            for (const torch::Tensor& pred : layers)
                match_assignment(pred, rep.poses, rep.points, rep.equivalence, rep.mask,
                                 o.match_points);
            lap("matching");
            for (const torch::Tensor& pred : layers)
                pose_losses(pred, rep.poses, rep.points, rep.mask, o.shape_points);
            lap("pose_losses");
            std::fprintf(stderr, "\n");
        }
        torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
        opt.step();
        last_loss = loss.item<double>();
        if (step >= a["warmup"]) {
            total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            cpu_total += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        }
    }
    const double mean = total / a["steps"], cpu_mean = cpu_total / a["steps"];
    nlohmann::json j = {{"impl", "cpp"},
                        {"threads", a["threads"]},
                        {"batch", B},
                        {"parts", P},
                        {"points", n},
                        {"layers", c.layers},
                        {"d_model", c.d_model},
                        {"samples", S},
                        {"shape_points", o.shape_points},
                        {"step_s", mean},
                        {"shapes_per_s", B / mean},
                        {"cpu_s_per_step", cpu_mean},
                        {"shapes_per_cpu_s", B / cpu_mean},
                        {"loss", last_loss}};
    std::printf("%s\n", j.dump().c_str());
    return 0;
}
