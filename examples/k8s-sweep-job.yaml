# A parameter sweep as a Kubernetes Indexed Job: pod k (0-based) runs shard
# k+1 of `completions`, writing into its own folder of a shared volume; a
# failed pod is retried and skips the runs its folder already holds.
#
#   kubectl create configmap formation-sweep --from-file=sweep.toml=my-sweep.toml
#   kubectl apply -f examples/k8s-sweep-job.yaml
#   kubectl wait --for=condition=complete job/formation-sweep --timeout=24h
#   # then, in any pod that mounts the volume:
#   formation sweep merge /results/shard-* --out /results/all
#
# The image is any image with `formation` on its PATH, for example one built
# from this repository with `cargo install --path crates/formation-cli`.
apiVersion: batch/v1
kind: Job
metadata:
  name: formation-sweep
spec:
  completionMode: Indexed
  completions: 16          # the number of shards N
  parallelism: 8           # pods at a time
  backoffLimitPerIndex: 3  # retries of one shard
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: formation:latest
          resources:
            requests: { cpu: "4", memory: 2Gi }
            limits: { cpu: "4", memory: 2Gi }
          env:
            - name: SHARDS
              value: "16"  # keep equal to completions
          command: ["/bin/sh", "-c"]
          args:
            - >-
              formation sweep /sweep/sweep.toml
              --out /results/shard-$((JOB_COMPLETION_INDEX + 1))
              --shard $((JOB_COMPLETION_INDEX + 1))/$SHARDS
              --jobs 4
          volumeMounts:
            - { name: sweep, mountPath: /sweep, readOnly: true }
            - { name: results, mountPath: /results }
      volumes:
        - name: sweep
          configMap: { name: formation-sweep }
        - name: results
          persistentVolumeClaim: { claimName: formation-results }  # ReadWriteMany
